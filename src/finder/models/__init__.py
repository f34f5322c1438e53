"""Finder models stage."""
