"""Finder harness stage."""
