"""Queries and their wording: the basic and spatial query sets, quality control, feedback cases, statistics."""
