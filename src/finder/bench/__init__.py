"""Finder bench stage."""
