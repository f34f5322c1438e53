"""Budgets and feedback in the benchmarks: the design-space sweep (paper Fig. 4), the per-method
frame and hint summary, and suites made of loose scene folders.

- :func:`sweep_methods` / :func:`budget_report`: ``finder bench budget`` runs one method at
  several frame caps (phrase budget fixed at the default 2) and several phrase budgets (frame
  cap fixed at the default 200); the phrase budget ``k`` sets both ``primary_phrases`` and
  ``support_phrases``. Each setting is a method string ``adaptive@frame_cap=50,primary_phrases=2,
  support_phrases=2`` (``finder.bench.methods``), so it logs and resumes like any method. The
  report is a Markdown table (S@1, S@0.5 and mean T_q per setting, and the largest number of
  frames any loop detected) and a two-panel SVG (S@1 and T_q against each budget).
- :func:`feedback_rows`: per method, the most frames detected in one loop (primary and support
  frames together; it must not exceed the cap), the multi-loop episodes and how often each hint
  kind changed the next loop in them (``LoopSnapshot.hint_effects``, logged by the runner).
- :func:`scenes_suite`: a ``Suite`` of scene folders that each hold ``queries.jsonl``
  (``finder world queries --scene DIR`` writes one), for ``finder bench ... --scene DIR``.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from finder.bench.measures import S_AT
from finder.bench.metrics import Outcome
from finder.errors import ConfigError, FinderError
from finder.plan.hints import HINT_KINDS

DEFAULT_CAPS = (25, 50, 100, 200, 400)
DEFAULT_PHRASES = (1, 2, 3)
S05, S1 = S_AT[0.5], S_AT[1.0]  # the sweep's measures; S1 is the one plotted


def setting_method(base: str, cap: int, phrases: int, detector: str = "") -> str:
    m = f"{base}@frame_cap={cap},primary_phrases={phrases},support_phrases={phrases}"
    return m + (f"+{detector}" if detector else "")


def sweep_methods(
    base: str = "adaptive",
    caps: Sequence[int] = DEFAULT_CAPS,
    phrases: Sequence[int] = DEFAULT_PHRASES,
    detector: str = "",
    default_cap: int = 200,
    default_phrases: int = 2,
    grid: bool = False,
) -> list[tuple[int, int, str]]:
    """(cap, phrase budget, method string) per setting: the cap sweep at the default phrase
    budget, then the phrase sweep at the default cap (``grid``: every pair)."""
    pairs = (
        [(c, p) for c in caps for p in phrases]
        if grid
        else [(c, default_phrases) for c in caps] + [(default_cap, p) for p in phrases]
    )
    out: list[tuple[int, int, str]] = []
    for c, p in pairs:
        if (c, p) not in [(a, b) for a, b, _ in out]:
            out.append((c, p, setting_method(base, c, p, detector)))
    return out


def check_budgets(base: str, caps: Sequence[int], phrases: Sequence[int]) -> None:
    """Refuse (ConfigError naming the option, before any work) a ``base`` that is no Finder preset
    and a frame cap or phrase budget that FinderConfig's own bounds refuse."""
    from pydantic import ValidationError

    from finder.config import PRESETS, preset

    if base not in PRESETS:
        raise ConfigError(
            f"--method {base!r}: the budget sweep sweeps a Finder preset", f"presets: {', '.join(PRESETS)}"
        )
    if not caps or not phrases:
        raise ConfigError("the sweep needs at least one frame cap and one phrase budget", "e.g. --caps 50 --phrases 2")
    checks = [("--caps", c, {"frame_cap": c}) for c in caps]
    checks += [("--phrases", k, {"primary_phrases": k, "support_phrases": k}) for k in phrases]
    for option, value, fields in checks:
        try:
            preset(base, **fields)
        except ValidationError as e:
            raise ConfigError(
                f"{option} {value}: {e.errors()[0]['msg']}", f"give {option} values FinderConfig accepts"
            ) from None


def _mean(xs: list[float]) -> float | None:
    return sum(xs) / len(xs) if xs else None


def setting_rows(settings: list[tuple[int, int, str]], results: Mapping[str, Sequence[Outcome]]) -> list[dict]:
    rows = []
    for cap, k, m in settings:
        outs = list(results.get(m, []))
        frames = [f for o in outs for f in o.extra.frames_per_loop or []]
        rows.append(
            {
                "frame_cap": cap,
                "phrases": k,
                "method": m,
                "n": len(outs),
                S05.key: S05(outs),
                S1.key: S1(outs),
                "T_q": _mean([o.time_s for o in outs]),
                "max_frames": max(frames) if frames else None,
            }
        )
    return rows


def _svg_panel(points: list[tuple[float, float, float]], x0: int, title: str, xlabel: str, log: bool) -> str:
    """One panel: S@1 (solid, left axis 0-100) and T_q (dashed, right axis) against x."""
    import math

    w, h, pad = 300, 220, 40
    if not points:
        return ""
    xs = [math.log2(p[0]) if log else p[0] for p in points]
    lo, hi = min(xs), max(xs)
    span = (hi - lo) or 1.0
    tmax = max(p[2] for p in points) or 1.0

    def X(x: float) -> float:
        return x0 + pad + (x - lo) / span * (w - 2 * pad)

    def Y(v: float, top: float) -> float:
        return 20 + (1 - v / top) * (h - 60)

    s1 = " ".join(f"{X(x):.1f},{Y(p[1], 100):.1f}" for x, p in zip(xs, points))
    tq = " ".join(f"{X(x):.1f},{Y(p[2], tmax):.1f}" for x, p in zip(xs, points))
    parts = [
        f'<text x="{x0 + w / 2}" y="14" text-anchor="middle" font-size="12">{title}</text>',
        f'<line x1="{x0 + pad}" y1="{h - 40}" x2="{x0 + w - pad}" y2="{h - 40}" stroke="#444"/>',
        f'<polyline fill="none" stroke="#1f77b4" stroke-width="2" points="{s1}"/>',
        f'<polyline fill="none" stroke="#d62728" stroke-width="2" stroke-dasharray="5,3" points="{tq}"/>',
        f'<text x="{x0 + w / 2}" y="{h - 8}" text-anchor="middle" font-size="11">{xlabel}</text>',
    ]
    for x, p in zip(xs, points):
        parts.append(f'<circle cx="{X(x):.1f}" cy="{Y(p[1], 100):.1f}" r="3" fill="#1f77b4"/>')
        parts.append(
            f'<text x="{X(x):.1f}" y="{Y(p[1], 100) - 6:.1f}" text-anchor="middle" font-size="9">{p[1]:.1f}</text>'
        )
        parts.append(f'<text x="{X(x):.1f}" y="{h - 26}" text-anchor="middle" font-size="10">{p[0]:g}</text>')
        parts.append(f'<circle cx="{X(x):.1f}" cy="{Y(p[2], tmax):.1f}" r="2.5" fill="#d62728"/>')
    return "\n".join(parts)


def svg_budget(rows: list[dict], default_cap: int = 200, default_phrases: int = 2) -> str:
    """Two panels as in the paper's Fig. 4: perception budget (frame cap) and phrase budget."""
    s1 = S1.key
    caps = sorted(
        (r["frame_cap"], r[s1], r["T_q"]) for r in rows if r["phrases"] == default_phrases and r[s1] is not None
    )
    phr = sorted((r["phrases"], r[s1], r["T_q"]) for r in rows if r["frame_cap"] == default_cap and r[s1] is not None)
    body = _svg_panel(caps, 0, "Perception budget", "frame cap", log=True) + _svg_panel(
        phr, 320, "Phrase budget", "phrases per target", log=False
    )
    legend = (
        f'<text x="10" y="236" font-size="10" fill="#1f77b4">solid: {S1.label} (%)</text>'
        '<text x="120" y="236" font-size="10" fill="#d62728">dashed: T_q (s per query, own scale)</text>'
    )
    return f'<svg xmlns="http://www.w3.org/2000/svg" width="640" height="244" font-family="sans-serif">\n{body}\n{legend}\n</svg>\n'


def budget_markdown(rows: list[dict]) -> str:
    head = f"| frame cap | phrases | n | {S05.label} | {S1.label} | T_q (s) | max frames/loop |\n" + "|---" * 7 + "|\n"

    def f(x: Any, d: int = 1) -> str:
        return "-" if x is None else (f"{x:.{d}f}" if isinstance(x, float) else str(x))

    return head + "".join(
        f"| {r['frame_cap']} | {r['phrases']} | {r['n']} | {f(r[S05.key])} | {f(r[S1.key])} | {f(r['T_q'], 3)} "
        f"| {f(r['max_frames'])} |\n"
        for r in rows
    )


def write_budget_report(
    settings: list[tuple[int, int, str]], results: Mapping[str, Sequence[Outcome]], out: Path, title: str
) -> str:
    from collections import Counter

    rows = setting_rows(settings, results)
    # the sweeps cross at the default setting: the cap and phrase budget that occur most often
    default_cap = Counter(c for c, _, _ in settings).most_common(1)[0][0]
    default_phrases = Counter(p for _, p, _ in settings).most_common(1)[0][0]
    text = f"# {title}\n\n" + budget_markdown(rows)
    bad = [r for r in rows if r["max_frames"] is not None and r["max_frames"] > r["frame_cap"]]
    text += "\nFrames per loop " + (
        f"EXCEED the cap in {len(bad)} setting(s)\n" if bad else "never exceed the cap in any setting\n"
    )
    out.mkdir(parents=True, exist_ok=True)
    (out / "budget.md").write_text(text)
    (out / "budget.json").write_text(json.dumps(rows, indent=1) + "\n")
    (out / "budget.svg").write_text(svg_budget(rows, default_cap, default_phrases))
    return text


# ---------------------------------------------------------------- frames and hints per method
def feedback_rows(results: Mapping[str, Sequence[Outcome]], caps: Mapping[str, int]) -> str:
    """Markdown: per method, max frames per loop vs its cap, multi-loop episodes, hint kinds' rates."""
    lines = [
        "| method | cap | max frames/loop | multi-loop | " + " | ".join(HINT_KINDS) + " |",
        "|---" * (4 + len(HINT_KINDS)) + "|",
    ]
    for m, outs in results.items():
        frames = [f for o in outs for f in o.extra.frames_per_loop or []]
        multi = [o for o in outs if o.loops > 1]
        rates = []
        for k in HINT_KINDS:
            n = sum(1 for o in multi if k in (o.extra.hint_kinds or []))
            rates.append(f"{100 * n / len(multi):.0f}%" if multi else "-")
        lines.append(
            f"| {m} | {caps.get(m, '-')} | {max(frames) if frames else '-'} | {len(multi)} | "
            + " | ".join(rates)
            + " |"
        )
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------- loose scene folders
def scenes_suite(dirs: Sequence[Path | str], query_set: str = "basic"):
    """A ``Suite`` of scene folders, each with the query file of ``query_set`` (queries.jsonl)."""
    from finder.world.queries.basic import query_file, read_queries, read_tasks
    from finder.world.suites import Suite, SuiteSceneData, derived_queries

    fname = query_file(query_set)
    scenes = []
    digest = hashlib.sha256()
    for d in dirs:
        p = Path(d).expanduser()
        if not p.is_dir():
            raise ConfigError(f"--scene {d}: no such folder", "pass a scene folder that holds queries.jsonl")
        info: dict[str, Any] = {}
        if (p / "build.json").is_file():  # a suite's scene folder: the scene may live in a subfolder
            try:
                info = json.loads((p / "build.json").read_text())
            except (OSError, ValueError, RecursionError):
                info = {}
            if not isinstance(info, dict):
                info = {}
            sub = info.get("scene_dir", ".")
            p = p / (sub if isinstance(sub, str) else ".")
        derived = derived_queries(p, query_set)  # "perturbed": from the spatial set
        if derived is None and not (p / fname).is_file():
            raise FinderError(
                f"--scene {d}: no {fname} in {p}", f"write it: finder world queries --scene {d} (set {query_set})"
            )
        for f in ("scene.json", fname):
            if (p / f).is_file():
                digest.update((p / f).read_bytes())
        name = str(info.get("name") or p.resolve().name)
        try:
            queries = read_queries(p / fname) if derived is None else derived
            tasks = read_tasks(p / "tasks.jsonl") if (p / "tasks.jsonl").is_file() else []
        except (OSError, UnicodeDecodeError) as e:  # a binary or unreadable file: bad input, not a crash
            raise ConfigError(
                f"--scene {d}: a query file in {p} cannot be read ({e})",
                f"rewrite it: finder world queries --scene {d}",
            ) from None
        scenes.append(SuiteSceneData(name, p, queries, tasks, info))
    if not scenes:
        raise ConfigError("no --scene folder given", "pass --scene DIR, a scene folder that holds queries.jsonl")
    names = [s.name for s in scenes]
    if len(set(names)) != len(names):
        raise ConfigError(f"--scene folders with the same name: {names}", "give each scene folder its own name")
    manifest = {"name": "scenes", "version": 0, "hash": digest.hexdigest()[:16], "scenes": [s.info for s in scenes]}
    root = Path(scenes[0].path).parent
    return Suite("scenes", 0, root, scenes, manifest, query_set)
