"""Benchmark reports: the paper's table layouts as markdown, CSV and JSON, and an SVG plot.

- ``main_table``: methods x (hard / simple / overall) x (S@0.5, S@1, LocErr) - Tables 2 and 4;
- ``scene_table``: per scene and split, query-weighted - Table 9;
- ``type_table``: object-type groups with S@0.5, S@1, S@3 and mean T_q - Table 8;
- ``form_rows``: language forms (``basic`` for the simple/hard set; superlative, negation, ...
  for the spatial set) x methods x (S@0.5, S@1, LocErr), beside the splits;
- ``perturbation_rows``: the perturbed set's kinds (typo, opener, ... and ``none``, the clean
  query) x methods x (S@1, clean S@1 over the same clean queries, delta) - only for outcomes
  that carry a perturbation (``finder bench retrieval --query-set perturbed``);
- ``time_rows``: where T_q goes - per method, each loop stage and its parts (detector
  pre/forward/post, lifting and merging, model calls), median/mean seconds per query and share.

Every measure (S@r, LocErr) is read from :mod:`finder.bench.measures`. The main and type
tables also count the queries that ended in an error ("Errors"): they
score as failures, so a non-zero count means the numbers beside it are not the method's.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from statistics import median

from finder.bench.measures import LOC_ERR, S_AT, Measure, fmt
from finder.bench.metrics import Outcome, Summary, form_table, group, split_table, summarize
from finder.timing import MODEL_CALLS, OTHER, OUTSIDE, TOTAL, lines, ordered
from finder.world.queries.forms import FORM_NAMES
from finder.world.queries.perturb import PERTURBATIONS
from finder.world.queries.spatial import FORMS as SPATIAL_FORMS

SPLITS = ("simple", "hard", "overall")
TYPES = ("large_fixed", "small_clutter", "thin_flat", "soft")
FORMS = ("basic", *SPATIAL_FORMS, *FORM_NAMES)  # report order; unknown forms follow sorted
SUMMARY_LINES = (MODEL_CALLS, OUTSIDE, TOTAL)  # the time table's last lines, after the stages
TABLE = (S_AT[0.5], S_AT[1.0], LOC_ERR)  # the measures of the main, scene and form tables
TYPE_TABLE = (S_AT[0.5], S_AT[1.0], S_AT[3.0])  # the success rates of the object-type table
PLOT = S_AT[1.0]  # the measure of plot.svg
PERTURB = S_AT[1.0]  # the measure of the perturbation table
ALL_PERTURBED = "all perturbed"  # the perturbation table's pooled row (every kind but "none")

_f = fmt  # a table cell (finder.bench.measures.fmt)


def value(s: Summary, m: Measure) -> float | None:
    """Measure ``m`` of summary ``s`` (S@r from ``s.s``, LocErr from ``s.loc_err``)."""
    return s.loc_err if m is LOC_ERR else s.s[m.key]


def cells(s: Summary, measures: Sequence[Measure] = TABLE) -> list[str]:
    """``measures`` of ``s``, each in its format."""
    return [m.format(value(s, m)) for m in measures]


def main_rows(results: Mapping[str, Sequence[Outcome]]) -> list[list[str]]:
    header = ["Method"] + [f"{m.label} {s}" for m in TABLE for s in SPLITS] + ["Errors"]
    rows = [header]
    for method, outs in results.items():
        t = split_table(outs)
        row = [method]
        for m in TABLE:
            row += [m.format(value(t[s], m)) for s in SPLITS]
        row.append(str(t["overall"].errors))
        rows.append(row)
    return rows


def scene_rows(results: Mapping[str, Sequence[Outcome]]) -> list[list[str]]:
    rows = [["Scene", "Split", "Num"] + [f"{m} {k.short or k.label}" for m in results for k in TABLE]]
    scenes = sorted({o.scene for outs in results.values() for o in outs})
    for scene in [*scenes, "Query Weighted"]:
        for split in ("hard", "simple", "overall"):
            row: list[str] = []
            num = 0
            for outs in results.values():
                sel = [
                    o
                    for o in outs
                    if (scene == "Query Weighted" or o.scene == scene) and (split == "overall" or o.split == split)
                ]
                s = summarize(sel)
                num = s.n
                row += cells(s)
            rows.append([scene, split.capitalize(), str(num), *row])
    return rows


def forms_of(results: Mapping[str, Sequence[Outcome]]) -> list[str]:
    """Language forms present in ``results``, in :data:`FORMS` order (others sorted after)."""
    present = {o.form for outs in results.values() for o in outs}
    return [f for f in FORMS if f in present] + sorted(present - set(FORMS))


def form_rows(results: Mapping[str, Sequence[Outcome]]) -> list[list[str]]:
    """Form x (queries, then per method S@0.5, S@1, LocErr, errors), plus an overall row."""
    keys = [*(k.label for k in TABLE), "Errors"]
    header = ["Form", "Num"] + [f"{m} {k}" for m in results for k in keys]
    rows = [header]
    tables = {m: form_table(outs) for m, outs in results.items()}
    overall = {m: summarize(outs) for m, outs in results.items()}
    for form in [*forms_of(results), "overall"]:
        row: list[str] = []
        num = 0
        for m in results:
            s = overall[m] if form == "overall" else tables[m].get(form, summarize([]))
            num = max(num, s.n)
            row += [*cells(s), str(s.errors)]
        rows.append([form, str(num), *row])
    return rows


def paired(outcomes: Sequence[Outcome], kind: str) -> tuple[list[Outcome], list[Outcome]]:
    """The outcomes of perturbation ``kind`` (:data:`ALL_PERTURBED`: every kind but ``none``)
    whose clean query has an outcome too, and those clean outcomes, one per variant."""
    clean = {o.extra.clean_id: o for o in outcomes if o.extra.perturbation == "none"}
    sel = [
        o
        for o in outcomes
        if o.extra.perturbation is not None
        and (o.extra.perturbation != "none" if kind == ALL_PERTURBED else o.extra.perturbation == kind)
        and o.extra.clean_id in clean
    ]
    return sel, [clean[o.extra.clean_id] for o in sel]


def perturbations_of(results: Mapping[str, Sequence[Outcome]]) -> list[str]:
    """Perturbation kinds present in ``results``, in PERTURBATIONS order (others sorted after)."""
    present = {str(o.extra.perturbation) for outs in results.values() for o in outs if o.extra.perturbation}
    return [k for k in PERTURBATIONS if k in present] + sorted(present - set(PERTURBATIONS))


def _delta(v: float | None, c: float | None) -> str:
    return "--" if v is None or c is None else f"{v - c:+.{PERTURB.digits}f}"


def perturbation_rows(results: Mapping[str, Sequence[Outcome]]) -> list[list[str]] | None:
    """Perturbation kind x (variants, then per method S@1, the clean S@1 over the same clean
    queries and the delta in points), plus the pooled row; None without perturbed outcomes."""
    kinds = perturbations_of(results)
    if not kinds:
        return None
    keys = (PERTURB.label, f"clean {PERTURB.label}", "delta")
    rows = [["Perturbation", "Num"] + [f"{m} {k}" for m in results for k in keys]]
    for kind in [*kinds, ALL_PERTURBED]:
        row: list[str] = []
        num = 0
        for outs in results.values():
            sel, clean = paired(outs, kind)
            v, c = PERTURB(sel), PERTURB(clean)
            num = max(num, len(sel))
            row += [PERTURB.format(v), PERTURB.format(c), _delta(v, c)]
        rows.append([kind, str(num), *row])
    return rows


def perturbation_json(outcomes: Sequence[Outcome]) -> dict[str, dict]:
    """summary.json's perturbation table of one method: kind -> n, S@1, clean S@1, delta."""
    out = {}
    for kind in [*perturbations_of({"": outcomes}), ALL_PERTURBED]:
        sel, clean = paired(outcomes, kind)
        v, c = PERTURB(sel), PERTURB(clean)
        out[kind] = {
            "n": len(sel),
            PERTURB.key: v,
            f"clean {PERTURB.key}": c,
            "delta": None if v is None or c is None else v - c,
        }
    return out


def type_rows(outcomes: Sequence[Outcome]) -> list[list[str]]:
    rows = [["Type", "Queries", *(m.label for m in TYPE_TABLE), "T_q (s)", "Errors"]]
    by = group(outcomes, "object_type")
    for t in [*TYPES, *sorted(k[0] for k in by if k[0] not in TYPES)]:
        outs = by.get((t,), [])
        if not outs:
            continue
        s = summarize(outs)
        rows.append([t, str(s.n), *cells(s, TYPE_TABLE), _f(s.mean_time_s, 3), str(s.errors)])
    return rows


def markdown(rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(rows[0]) + " |", "|" + "---|" * len(rows[0])]
    out += ["| " + " | ".join(r) + " |" for r in rows[1:]]
    return "\n".join(out)


def to_csv(rows: list[list[str]]) -> str:
    buf = io.StringIO()
    csv.writer(buf).writerows(rows)
    return buf.getvalue()


def summaries_json(results: Mapping[str, Sequence[Outcome]]) -> dict:
    def dump(s: Summary) -> dict:
        return s.model_dump()

    out = {
        m: {
            "splits": {k: dump(v) for k, v in split_table(o).items()},
            "types": {k[0]: dump(summarize(v)) for k, v in group(o, "object_type").items()},
            "forms": {k: dump(v) for k, v in form_table(o).items()},
            "scenes": {k[0]: {sk: dump(sv) for sk, sv in split_table(v).items()} for k, v in group(o, "scene").items()},
        }
        for m, o in results.items()
    }
    for m, o in results.items():  # only a perturbed set's summary has the perturbation table
        if any(x.extra.perturbation for x in o):
            out[m]["perturbations"] = perturbation_json(o)
    return out


def svg_bars(results: Mapping[str, Sequence[Outcome]], metric: str = PLOT.key, width: int = 640) -> str:
    """Grouped bars of ``metric`` (a success rate's key) per split and method (no plotting dependency needed)."""
    methods = list(results)
    vals = {m: split_table(o) for m, o in results.items()}
    colours = ["#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3", "#8c8c8c", "#ccb974"]
    h, top, left, bottom = 320, 30, 40, 60
    gw = (width - left - 10) / len(SPLITS)
    bw = gw * 0.8 / max(1, len(methods))
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{h}" font-family="sans-serif" '
        f'font-size="11"><text x="{left}" y="18" font-size="13">{metric} (%) by split</text>'
    ]
    for gi, split in enumerate(SPLITS):
        x0 = left + gi * gw + gw * 0.1
        parts.append(f'<text x="{x0 + gw * 0.4:.0f}" y="{h - bottom + 15}" text-anchor="middle">{split}</text>')
        for mi, m in enumerate(methods):
            v = vals[m][split].s.get(metric, 0.0)
            v = 0.0 if v != v else v
            bh = (h - top - bottom) * v / 100.0
            x = x0 + mi * bw
            parts.append(
                f'<rect x="{x:.1f}" y="{h - bottom - bh:.1f}" width="{bw * 0.9:.1f}" height="{bh:.1f}" '
                f'fill="{colours[mi % len(colours)]}"><title>{m}: {v:.1f}</title></rect>'
            )
            parts.append(
                f'<text x="{x + bw * 0.45:.1f}" y="{h - bottom - bh - 3:.1f}" text-anchor="middle" '
                f'font-size="9">{v:.0f}</text>'
            )
    for mi, m in enumerate(methods):
        y = h - 30 + 12 * (mi // 4)
        x = left + (mi % 4) * 150
        parts.append(
            f'<rect x="{x}" y="{y - 8}" width="9" height="9" fill="{colours[mi % len(colours)]}"/>'
            f'<text x="{x + 13}" y="{y}">{m}</text>'
        )
    parts.append("</svg>")
    return "\n".join(parts)


def model_rows(results: Mapping[str, Sequence[Outcome]]) -> list[list[str]] | None:
    """Per-method model usage per query (only for methods with model-backed stages)."""
    rows = [["Method", "Queries", "Calls/q", "Tokens/q", "Model s/q", "Cache hit %", "Fallbacks/q"]]
    for m, outs in results.items():
        tot = [(o.extra.models or {}).get("total") for o in outs]
        if not any(tot) or not outs:
            continue
        n = len(outs)
        calls = sum(t["calls"] for t in tot if t)
        hits = sum(t["cache_hits"] for t in tot if t)
        toks = sum(t["prompt_tokens"] + t["completion_tokens"] for t in tot if t)
        lat = sum(t["latency_s"] for t in tot if t)
        fb = sum(len(o.extra.fallbacks or []) for o in outs)
        rows.append(
            [
                m,
                str(n),
                _f(calls / n),
                _f(toks / n, 0),
                _f(lat / n, 3),
                _f(100.0 * hits / calls if calls else 0.0, 1),
                _f(fb / n),
            ]
        )
    return rows if len(rows) > 1 else None


def _q_lines(o: Outcome) -> dict[tuple[str, str], float] | None:
    """One outcome's ``extra.timings`` as (stage, part) -> seconds (finder.timing.lines), its
    total taken from ``time_s`` when the log predates it; None without timings (baselines)."""
    if not o.extra.timings:
        return None
    t = {str(k): float(v) for k, v in o.extra.timings.items()}
    t.setdefault(TOTAL, float(o.time_s))
    return {(ln.stage, ln.part): ln.seconds for ln in lines(t)}


def time_rows(results: Mapping[str, Sequence[Outcome]]) -> list[list[str]] | None:
    """Where T_q goes, per method: median and mean seconds per query of each stage and part,
    and the mean's share of the mean T_q (a stage a query skipped counts 0 s for that query).
    Logs without parts show stages only; methods without timings (static-map) have no rows."""
    rows = [["Method", "Stage", "Part", "Median s/q", "Mean s/q", "Share %"]]
    for m, outs in results.items():
        per_q = [q for q in map(_q_lines, outs) if q is not None]
        if not per_q:
            continue
        keys = list(dict.fromkeys(k for q in per_q for k in q))
        vals = {k: [q.get(k, 0.0) for q in per_q] for k in keys}
        mean = {k: sum(v) / len(v) for k, v in vals.items()}
        total = mean.get((TOTAL, ""), 0.0)
        rank = {s: i for i, s in enumerate(ordered(k[0] for k in keys if k[0] not in SUMMARY_LINES))}
        rank |= {s: len(rank) + i for i, s in enumerate(SUMMARY_LINES)}
        # stage, then its parts biggest first and its rest last; the summary lines at the end
        keys.sort(key=lambda k: (rank[k[0]], k[1] != "", k[1] == OTHER, -mean[k]))
        for k in keys:
            share = 100.0 * mean[k] / total if total > 0 else float("nan")
            rows.append([m, k[0], k[1], _f(median(vals[k]), 3), _f(mean[k], 3), _f(share, 1)])
    return rows if len(rows) > 1 else None


def write_reports(
    results: Mapping[str, Sequence[Outcome]], out: Path, title: str = "Object Retrieval", extra_md: str = ""
) -> str:
    """Write report.md, CSVs, summary.json and plot.svg into ``out``; return the markdown."""
    out = Path(out)
    main, scenes, forms = main_rows(results), scene_rows(results), form_rows(results)
    types = {m: type_rows(o) for m, o in results.items()}
    md = [f"# {title}", "", "## Methods (S@r in %, LocErr in m)", "", markdown(main), ""]
    md += ["## Language forms (S@r in %, LocErr in m)", "", markdown(forms), ""]
    perturbed = perturbation_rows(results)
    if perturbed:
        md += ["## S@1 by perturbation (in %; clean S@1 over the same clean queries, delta in points)", ""]
        md += [markdown(perturbed), ""]
    for m, rows in types.items():
        md += [f"## Object types: {m}", "", markdown(rows), ""]
    usage = model_rows(results)
    if usage:
        md += ["## Model usage", "", markdown(usage), ""]
    times = time_rows(results)
    if times:
        md += ["## Where the time goes (T_q per query: stages, their parts, model calls)", "", markdown(times), ""]
    md += ["## Per scene", "", markdown(scenes), "", extra_md]
    text = "\n".join(md)
    (out / "report.md").write_text(text)
    (out / "main.csv").write_text(to_csv(main))
    (out / "scenes.csv").write_text(to_csv(scenes))
    (out / "forms.csv").write_text(to_csv(forms))
    (out / "types.csv").write_text("".join(to_csv([[m, *r] for r in rows]) for m, rows in types.items()))
    (out / "summary.json").write_text(json.dumps(summaries_json(results), indent=1))
    (out / "plot.svg").write_text(svg_bars(results))
    if times:
        (out / "timings.csv").write_text(to_csv(times))
    if perturbed:
        (out / "perturbations.csv").write_text(to_csv(perturbed))
    return text


def write_task_report(
    out: Path,
    title: str,
    note: str,
    rows: list[list[str]],
    summaries: Mapping[str, Mapping],
    by_kind: str,
    kinds_title: str,
    extra_md: str = "",
    *,
    kinds_csv: str | None = None,
    csvs: Mapping[str, list[list[str]]] | None = None,
) -> str:
    """The report of a task benchmark (``finder bench sequential`` / ``qa``): the methods table
    ``rows`` and a method x kind table of ``summaries[m][by_kind]`` as report.md, main.csv (and
    the kind table as ``kinds_csv``, other tables as ``csvs``: file name -> rows), the summaries
    as summary.json; returns the markdown."""
    kinds = sorted({k for s in summaries.values() for k in s[by_kind]})
    krows = [["Method", *kinds]] + [[m, *(_f(s[by_kind].get(k)) for k in kinds)] for m, s in summaries.items()]
    md = [f"# {title}", "", note, "", markdown(rows), "", f"## {kinds_title}", "", markdown(krows), "", extra_md]
    text = "\n".join(md)
    (out / "report.md").write_text(text)
    (out / "main.csv").write_text(to_csv(rows))
    if kinds_csv:
        (out / kinds_csv).write_text(to_csv(krows))
    for name, crows in (csvs or {}).items():
        (out / name).write_text(to_csv(crows))
    (out / "summary.json").write_text(json.dumps(summaries, indent=1))
    return text
