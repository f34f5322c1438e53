"""Finder: agentic closed-loop object finding in posed RGB-D recordings."""

__version__ = "0.1.0"
