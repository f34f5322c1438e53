"""Shared test set-up: plugins, markers and the scene fixtures most test modules use.

- ``support.isolation``: a test marked ``native`` runs in a child pytest process, so a native
  crash (llama.cpp, torch) fails only that test;
- ``support.require_deps``: with ``CI`` set (or ``FINDER_REQUIRE_TEST_DEPS=1``) a test or module
  skipped because a dependency of the test extras is missing fails the run instead;
- marker ``slow``: tests that take more than about 5 s (``-m "not slow"`` leaves them out;
  ``make test`` runs them all);
- ``FINDER_TEXT_SIMILARITY=lexical`` unless already set: the suite's outcomes do not depend on
  whether the ``embed`` extra (MiniLM) is installed; tests of MiniLM ask for it by name;
- fixtures: ``tiny_scene``, ``demo_suite``, ``demo_suite_folder`` (factories in tests/support/scenes.py).

tests/ is on sys.path (pytest's rootdir-based ``prepend`` import mode), so helpers import as
``support.<module>``.
"""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("FINDER_TEXT_SIMILARITY", "lexical")

pytest_plugins = ["support.isolation", "support.require_deps"]


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: takes more than about 5 s; deselect with -m 'not slow'")


@pytest.fixture
def tiny_scene(tmp_path):
    """Three real PNG frames in tmp_path looking at the box ``scenes.BOX_MIN..BOX_MAX`` (kitchen_1)."""
    from support import scenes  # imported when used: a broken finder import fails only its tests

    return scenes.tiny_scene(tmp_path)


@pytest.fixture(scope="module")
def demo_suite():
    """The shipped demo scene as a one-scene benchmark suite (``finder.world.suites.Suite``)."""
    from support import scenes

    return scenes.demo_suite()


@pytest.fixture
def demo_suite_folder(tmp_path):
    """tmp_path/suite: a suite folder over the shipped demo scene, as `finder world suite` writes."""
    from support import scenes

    return scenes.demo_suite_folder(tmp_path / "suite")
