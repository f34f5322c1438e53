"""Missing test dependencies fail CI (a plugin that tests/conftest.py loads through ``pytest_plugins``).

Test modules skip when an optional dependency is absent (``pytest.importorskip``, or our own
``pytest.skip`` naming the extra to install). On a developer's machine that is what we want; in CI,
where ``make test`` installed every test extra, such a skip means the install is broken and the
tests it hides did not run. So when the rule is on:

- a test whose skip reason says a dependency is missing (``MISSING``) fails instead, with the reason;
- a whole module skipped for that reason (at import, so there is no test to fail) is listed at the
  end of the run, and the run exits 1 (tests failed);
- reasons that are the machine's, not the install's (``MACHINE``: no Chromium binary for the
  browser test, no Rerun viewer or display for ``--rerun-spawn``), stay skips.

The rule is on when ``FINDER_REQUIRE_TEST_DEPS`` is ``1`` (``0`` turns it off), or, with that unset,
when ``CI`` is set to anything but ``0``/``false`` (CI services set ``CI=true``).
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping

import pytest

ENV = "FINDER_REQUIRE_TEST_DEPS"

# importorskip's own reason, and the words our skips use when a package or the installed script is missing
MISSING = re.compile(
    r"could not import |\bis not installed\b|\(extra '[^']+'|\bpip install\b|"
    r"no installed `finder` script",
    re.IGNORECASE,
)
# legitimately machine-dependent: these stay skips even in CI
MACHINE = re.compile(r"no Chromium|Rerun viewer|needs a display|DISPLAY/WAYLAND_DISPLAY", re.IGNORECASE)

_OFF = ("", "0", "false", "no", "off")


def required(env: Mapping[str, str] = os.environ) -> bool:
    """Whether a missing test dependency fails the run (see the module's docstring)."""
    if env.get(ENV) is not None:
        return env[ENV].strip().lower() not in _OFF
    return env.get("CI", "").strip().lower() not in _OFF


def skip_reason(report) -> str | None:
    """The reason of a skip report (``None`` for anything else, xfail included)."""
    if not report.skipped or hasattr(report, "wasxfail"):
        return None
    lr = report.longrepr
    text = str(lr[2]) if isinstance(lr, tuple) and len(lr) == 3 else str(lr)
    return text.removeprefix("Skipped: ")


def missing_dependency(reason: str | None) -> bool:
    """Whether a skip reason says a dependency is missing (and is not the machine's)."""
    return bool(reason) and bool(MISSING.search(reason)) and not MACHINE.search(reason)


def pytest_configure(config):
    if required():
        config.pluginmanager.register(RequireTestDeps(), "finder-require-test-deps")


class RequireTestDeps:
    """The rule's hooks, one instance per pytest run (registered only when the rule is on)."""

    def __init__(self):
        self.found: list[tuple[str, str]] = []  # (node id, reason) of every missing dependency
        self.modules: list[str] = []  # of those, the modules skipped whole

    @pytest.hookimpl(wrapper=True)
    def pytest_runtest_makereport(self, item, call):
        report = yield
        reason = skip_reason(report)
        if missing_dependency(reason):
            report.outcome = "failed"
            report.longrepr = (
                f"a test dependency is missing: {reason}\n"
                f"(a skip for a missing dependency fails when CI or {ENV}=1 is set; "
                f"`make test` installs the test extras)"
            )
            report.missing_test_dependency = reason  # travels with the report (crash isolation's child)
        return report

    def pytest_runtest_logreport(self, report):
        reason = getattr(report, "missing_test_dependency", None)
        if reason and report.failed and report.when != "teardown":
            self.found.append((report.nodeid, reason))

    def pytest_collectreport(self, report):
        reason = skip_reason(report)
        if missing_dependency(reason):
            self.found.append((report.nodeid, reason))
            self.modules.append(report.nodeid)

    def pytest_sessionfinish(self, session):
        if self.modules and session.exitstatus in (pytest.ExitCode.OK, pytest.ExitCode.NO_TESTS_COLLECTED):
            session.exitstatus = pytest.ExitCode.TESTS_FAILED

    def pytest_terminal_summary(self, terminalreporter):
        if not self.found:
            return
        tr = terminalreporter
        tr.section("missing test dependencies", sep="=", red=True, bold=True)
        for nodeid, reason in self.found:
            tr.line(f"FAILED {nodeid} - {reason}", red=True)
        tr.line(
            f"(CI or {ENV}=1: a skip for a missing dependency fails the run; `make test` installs "
            f"the test extras; {ENV}=0 turns this off)"
        )
