"""Finder evidence stage."""
