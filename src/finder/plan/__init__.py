"""Finder plan stage."""
