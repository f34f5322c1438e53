"""Helpers shared by the tests (no tests here): importable as ``support.<module>`` because pytest
puts tests/ on sys.path (rootdir-based ``prepend`` import of tests/conftest.py and the test modules)."""
