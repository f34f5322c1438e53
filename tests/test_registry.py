"""The registry loads its built-ins on first lookup, in any import order and from any thread."""

from __future__ import annotations

import json
import subprocess
import sys

KINDS = {
    "planner": "rule",
    "router": "scope",
    "detector": "annotation",
    "candidates": "geometric",
    "evidence": "geometric",
    "selection_planner": "typed",
    "selector": "evidence",
    "judge": "evidence",
    "model": "openai",
    "scene_format": "native",
}


def fresh(code: str) -> str:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True).stdout


def test_every_kind_is_available_in_a_fresh_interpreter_importing_only_the_registry():
    out = json.loads(
        fresh(
            "import json; from finder.registry import available\n"
            f"print(json.dumps({{k: available(k) for k in {list(KINDS)!r}}}))"
        )
    )
    for kind, name in KINDS.items():
        assert name in out[kind], (kind, out[kind])


def test_a_lookup_after_importing_the_interfaces_finds_the_builtins():
    # the reported ordering bug: available() first, then import finder.stages, then lookup
    out = fresh(
        "from finder.registry import available, lookup\navailable('judge')\nimport finder.stages\n"
        "print(lookup('judge', 'evidence').__name__)"
    )
    assert out.strip() == "EvidenceJudge" or out.strip().endswith("Judge")


def test_first_lookups_from_many_threads_at_once_all_succeed():
    out = fresh(
        "import threading\nfrom finder.registry import lookup\nerrs = []\nbarrier = threading.Barrier(8)\n"
        "def go():\n    barrier.wait()\n    try:\n        lookup('planner', 'rule'); lookup('judge', 'evidence')\n"
        "    except Exception as e:\n        errs.append(repr(e))\n"
        "ts = [threading.Thread(target=go) for _ in range(8)]\n[t.start() for t in ts]\n[t.join() for t in ts]\n"
        "print(len(errs), errs[:1])"
    )
    assert out.startswith("0 "), out
