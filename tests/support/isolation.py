"""Crash isolation: a test marked ``native`` runs in a child pytest process (a plugin that
tests/conftest.py loads through ``pytest_plugins``).

Native code that has crashed here before (llama.cpp in process, torch models) must not take
the whole suite down: a segfault in the child becomes one failed test whose message names
the child's signal and shows the tail of its output, and every other test still runs and
reports. The child runs the same node id with the same rootdir and options; its reports are
serialized back (pytest's own report serialization) and logged as the parent's.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile

import pytest

CHILD_ENV = "FINDER_TEST_CHILD_REPORTS"
CHILD_TIMEOUT = float(os.environ.get("FINDER_TEST_CHILD_TIMEOUT", "900"))


def pytest_configure(config):
    config.addinivalue_line("markers", "native: runs in a child process, so a native crash fails only this test")


# fixtures that load torch models (tests/perceive/test_detectors_hf.py): their tests are native too
NATIVE_FIXTURES = {"hf", "tiny"}


def pytest_collection_modifyitems(config, items):
    for item in items:
        if NATIVE_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.native)


# ---------------------------------------------------------------- child side
def pytest_runtest_logreport(report):
    path = os.environ.get(CHILD_ENV)
    if path:
        config = _CONFIG["config"]
        data = config.hook.pytest_report_to_serializable(config=config, report=report)
        with open(path, "a") as fh:
            fh.write(json.dumps(data) + "\n")


_CONFIG: dict = {}


@pytest.hookimpl(tryfirst=True)
def pytest_sessionstart(session):
    _CONFIG["config"] = session.config


# ---------------------------------------------------------------- parent side
def _signal_name(rc: int) -> str:
    try:
        return signal.Signals(-rc).name
    except ValueError:
        return f"signal {-rc}"


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_protocol(item, nextitem):
    if os.environ.get(CHILD_ENV) or item.get_closest_marker("native") is None:
        return None
    from _pytest.reports import TestReport

    ihook = item.ihook
    ihook.pytest_runtest_logstart(nodeid=item.nodeid, location=item.location)
    fd, path = tempfile.mkstemp(prefix="finder-child-", suffix=".jsonl")
    os.close(fd)
    cmd = [
        sys.executable,
        "-m",
        "pytest",
        item.nodeid,
        "-q",
        "-p",
        "no:cacheprovider",
        "--no-header",
        "--rootdir",
        str(item.config.rootpath),
        "-o",
        "addopts=",
    ]
    env = {**os.environ, CHILD_ENV: path}
    try:
        cp = subprocess.run(
            cmd,
            cwd=str(item.config.invocation_params.dir),
            env=env,
            capture_output=True,
            text=True,
            timeout=CHILD_TIMEOUT,
            stdin=subprocess.DEVNULL,
        )
        rc, out = cp.returncode, cp.stdout + cp.stderr
    except subprocess.TimeoutExpired as e:
        rc, out = None, (e.stdout or "") if isinstance(e.stdout, str) else ""
    with open(path) as fh:
        reports = [
            item.config.hook.pytest_report_from_serializable(config=item.config, data=json.loads(line))
            for line in fh
            if line.strip()
        ]
    os.unlink(path)
    reports = [r for r in reports if r.nodeid == item.nodeid]
    for r in reports:
        if isinstance(r.longrepr, list):  # a skip's (path, line, reason) comes back as a JSON list
            r.longrepr = tuple(r.longrepr)
    for r in reports:
        ihook.pytest_runtest_logreport(report=r)
    whens = {r.when for r in reports}
    if rc is None or rc < 0 or "teardown" not in whens:
        why = (
            f"timed out after {CHILD_TIMEOUT:.0f} s"
            if rc is None
            else f"was killed by {_signal_name(rc)}"
            if rc < 0
            else f"exited with {rc} before the test finished"
        )
        tail = "\n".join(out.splitlines()[-40:])
        longrepr = f"the test's child process {why} (a native crash is isolated to this test)\n{tail}"
        when = "call" if "setup" in whens else "setup"
        ihook.pytest_runtest_logreport(
            report=TestReport(item.nodeid, item.location, {k: 1 for k in item.keywords}, "failed", longrepr, when)
        )
    # what the parent set up for earlier tests (module and session fixtures) is torn down as the
    # normal protocol would after this item
    item.session._setupstate.teardown_exact(nextitem)
    ihook.pytest_runtest_logfinish(nodeid=item.nodeid, location=item.location)
    return True
