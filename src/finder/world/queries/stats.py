"""Suite statistics in the form of the paper's Table 6 (plus Table 8 object profiles).

Works on a built suite folder (``suite.json``) or on a single scene folder that
holds ``queries.jsonl`` (then scene facts are read from the scene itself).
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path
from typing import Any

from finder.errors import FinderError
from finder.world.queries.basic import Query, read_queries, read_tasks

TABLE6_ROWS = [
    ("scenes", "Number of scenes"),
    ("rooms", "Total rooms"),
    ("rooms_per_scene", "Avg. rooms per scene"),
    ("targets", "Total target objects"),
    ("targets_per_scene", "Avg. target objects per scene"),
    ("views", "Indexed RGB-D views"),
    ("views_per_scene", "Avg. indexed RGB-D views per scene"),
    ("simple", "Simple queries"),
    ("hard", "Hard queries"),
    ("single", "Single-object queries"),
    ("tasks", "Sequential tasks"),
    ("categories", "Query-target categories"),
]
TYPE_ROWS = [
    ("large_fixed", "Large fixed"),
    ("small_clutter", "Small clutter"),
    ("thin_flat", "Thin / flat"),
    ("soft", "Soft items"),
]


def _scene_facts(scene_dir: Path) -> dict[str, Any]:
    """Rooms, views and retrievable objects of a lone scene folder (no manifest)."""
    from finder.scene import load_scene
    from finder.world.queries.qc import QCConfig, visibility_stats

    scene = load_scene(scene_dir)
    qc = QCConfig()
    vis = visibility_stats(scene, qc) if scene.has_instances else {}
    facts = {
        "name": scene.name,
        "rooms": len(scene.rooms),
        "views": len(scene.frames),
        "retrievable": sum(
            1 for o in scene.objects if o.kind != "structure" and o.id in vis and vis[o.id].n_views >= qc.min_views
        ),
    }
    try:  # a scene built by a suite records its QC drop counts
        facts["drops"] = json.loads((scene_dir / "build.json").read_text()).get("drops", {})
    except (OSError, ValueError):
        pass
    return facts


def collect_stats(path: Path | str) -> dict[str, Any]:
    """Table 6 figures (and breakdowns) for a suite folder or a scene folder with queries."""
    p = Path(path)
    entries: list[tuple[dict, list[Query], int]] = []
    if (p / "suite.json").is_file():
        from finder.world.suites import load_suite

        suite = load_suite(p)
        for s in suite.scenes:
            entries.append((s.info, s.queries, len(s.tasks)))
        title = f"{suite.name} v{suite.version}"
    elif (p / "queries.jsonl").is_file():
        tasks = read_tasks(p / "tasks.jsonl") if (p / "tasks.jsonl").is_file() else []
        entries.append((_scene_facts(p), read_queries(p / "queries.jsonl"), len(tasks)))
        title = entries[0][0]["name"]
    else:
        raise FinderError(
            f"{p} holds neither suite.json nor queries.jsonl",
            "pass a suite folder (finder world suite) or a scene with queries (finder world queries)",
        )
    n = len(entries)
    queries = [q for _, qs, _ in entries for q in qs]
    st: dict[str, Any] = {
        "title": title,
        "scenes": n,
        "rooms": sum(e["rooms"] for e, _, _ in entries),
        "targets": sum(e.get("retrievable", 0) for e, _, _ in entries),
        "views": sum(e["views"] for e, _, _ in entries),
        "simple": sum(q.split == "simple" for q in queries),
        "hard": sum(q.split == "hard" for q in queries),
        "single": len(queries),
        "tasks": sum(t for _, _, t in entries),
        "categories": len({q.category for q in queries}),
        "queried_targets": len({(q.scene, q.target_id) for q in queries}),
    }
    for key in ("rooms", "targets", "views"):
        st[f"{key}_per_scene"] = st[key] / n if n else 0.0
    st["object_types"] = dict(Counter(q.object_type for q in queries))
    st["relations"] = dict(Counter(r for q in queries for r in q.relations).most_common())
    st["valid_set_sizes"] = dict(sorted(Counter(len(q.valid_ids) for q in queries).items()))
    drops: Counter = Counter()
    for e, _, _ in entries:
        for split, reasons in (e.get("drops") or {}).items():
            drops.update({f"{split}:{r}": c for r, c in reasons.items()})
    st["drops"] = dict(sorted(drops.items()))
    return st


def _fmt(v: Any) -> str:
    return f"{v:,.1f}" if isinstance(v, float) else f"{v:,}"


def stats_markdown(st: dict[str, Any]) -> str:
    """Table 6 as a markdown table, then the object-type and relation breakdowns."""
    lines = [f"| Statistic | {st['title']} |", "|---|---:|"]
    lines += [f"| {label} | {_fmt(st[key])} |" for key, label in TABLE6_ROWS]
    lines += ["", "| Object type (Table 8) | Queries |", "|---|---:|"]
    lines += [f"| {label} | {st['object_types'].get(key, 0):,} |" for key, label in TYPE_ROWS]
    lines += ["", "| Relation | Queries |", "|---|---:|"]
    lines += [f"| {r} | {c:,} |" for r, c in st["relations"].items()]
    if st["drops"]:
        lines += ["", "| Dropped targets (split:reason) | Count |", "|---|---:|"]
        lines += [f"| {r} | {c:,} |" for r, c in st["drops"].items()]
    return "\n".join(lines)


def print_stats(st: dict[str, Any], markdown: bool = False) -> None:
    """Print the statistics as rich tables (or markdown)."""
    if markdown:
        print(stats_markdown(st))
        return
    from rich.console import Console
    from rich.table import Table

    console = Console()
    t = Table(title=f"Dataset statistics (paper Table 6): {st['title']}")
    t.add_column("Statistic")
    t.add_column("Value", justify="right")
    for key, label in TABLE6_ROWS:
        t.add_row(label, _fmt(st[key]))
    console.print(t)
    b = Table(title="Queries by object type (Table 8) and relation")
    b.add_column("Group")
    b.add_column("Queries", justify="right")
    for key, label in TYPE_ROWS:
        b.add_row(label, _fmt(st["object_types"].get(key, 0)))
    for r, c in st["relations"].items():
        b.add_row(f"relation: {r}", _fmt(c))
    for r, c in st["drops"].items():
        b.add_row(f"dropped {r}", _fmt(c))
    console.print(b)


def stats_json(st: dict[str, Any]) -> str:
    return json.dumps(st, indent=1, sort_keys=True)
