"""Finder verify stage."""
