"""Finder perceive stage."""
