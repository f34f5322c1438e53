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

Layout mirrors the package: tests/<subpackage>/ holds the tests of ``finder.<subpackage>``
(scene, language, plan, perceive, evidence, verify, models, bench, world, harness, service,
report, geometry); tests of the top-level modules (config, stages, loop, cli, state, limits) and
of the whole tree (layering, code shape) stay in tests/. Test file names are unique across folders.

tests/ is on sys.path (pytest's rootdir-based ``prepend`` import mode), so helpers import as
``support.<module>``.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

# Test modules share stand-ins by importing each other by name (``from test_feedback_hints import
# SCENE``) across the package folders: every folder of tests/ is on sys.path, as pytest's prepend
# mode puts a folder there only once one of its modules is collected (names are unique, see above).
for _folder in sorted(p for p in Path(__file__).resolve().parent.iterdir() if p.is_dir() and p.name != "support"):
    if (_folder / "__init__.py").exists() or _folder.name.startswith((".", "_")):
        continue
    if str(_folder) not in sys.path:
        sys.path.append(str(_folder))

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
