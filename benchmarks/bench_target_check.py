"""Issue 26, deliverables 1 and 8: the target is always a noun phrase that names an object, and
details no stage can check are noted, never fatal.

Runs the hand-made queries of ``benchmarks/queries/issue26_targets.jsonl`` on the demo scene
(the annotation detector, preset adaptive) and scores each by its ``kind``:

- ``no_object``: right when the result is ``not_found`` after zero loops (nothing detected);
- every other kind: right when the plan's target (or the found label) is the expected category
  and the result is ``found`` at one of the expected object ids (the nearest object of the found
  label); a case without ids (no such object in the demo) is scored by the plan's target alone
  (the plan without a scene where the episode ends before a loop: "the cellar" is no demo room).

    FINDER_TEXT_SIMILARITY=lexical .venv/bin/python benchmarks/bench_target_check.py [--out rows.jsonl]
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from finder.api import Finder
from finder.scene import load_scene

HERE = Path(__file__).parent
QUERIES = HERE / "queries" / "issue26_targets.jsonl"
DEMO = HERE.parent / "src" / "finder" / "data" / "demo"


def _found_id(scene, label: str | None, centroid) -> int | None:
    """The object of category ``label`` nearest the found centroid."""
    if label is None or centroid is None:
        return None
    same = [o for o in scene.objects if o.category == label]
    return min(same, key=lambda o: math.dist(o.centroid, centroid)).id if same else None


def _plan(query: str):
    """The rule planner's plan without a scene (``finder parse``), None where it refuses."""
    from finder.config import FinderConfig
    from finder.errors import RequestError
    from finder.plan.rule_planner import RulePlanner
    from finder.state import FinderRequest, LoopState

    request = FinderRequest(query=query)
    try:
        return RulePlanner().plan(request, LoopState(request=request), None, FinderConfig())
    except RequestError:
        return None


def run(path: Path = QUERIES) -> list[dict]:
    scene = load_scene(DEMO)
    finder = Finder("adaptive")
    rows = []
    for line in path.read_text().splitlines():
        case = json.loads(line)
        res = finder.find(scene, case["query"])
        plan = res.trace[0].plan if res.trace else _plan(case["query"])
        got = _found_id(scene, res.label, res.centroid) if res.status == "found" else None
        if case["kind"] == "no_object":
            ok = res.status == "not_found" and res.loops_used == 0
        elif not case.get("ids"):  # nothing of the kind in the demo scene: the plan is scored
            ok = plan is not None and plan.primary.name == case["target"]
        else:
            target_ok = plan is not None and case["target"] in (plan.primary.name, res.label)
            ok = target_ok and res.status == "found" and got in case["ids"]
        rows.append(
            {
                "query": case["query"],
                "kind": case["kind"],
                "ok": ok,
                "status": res.status,
                "loops": res.loops_used,
                "target": plan.primary.name if plan else None,
                "found": got,
                "reason": res.reason,
                "notes": plan.notes if plan else "",
            }
        )
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, help="write one JSON row per query here")
    args = ap.parse_args()
    rows = run()
    for r in rows:
        mark = "ok " if r["ok"] else "BAD"
        print(
            f"{mark} [{r['kind']}] {r['query']!r}: {r['status']} loops={r['loops']} target={r['target']} found={r['found']}"
        )
        if not r["ok"]:
            print(f"      reason: {r['reason']}")
    kinds = sorted({r["kind"] for r in rows})
    for k in kinds:
        sub = [r for r in rows if r["kind"] == k]
        print(f"{k}: {sum(r['ok'] for r in sub)}/{len(sub)}")
    print(f"all: {sum(r['ok'] for r in rows)}/{len(rows)}")
    if args.out:
        args.out.write_text("".join(json.dumps(r) + "\n" for r in rows))


if __name__ == "__main__":
    main()
