"""One self-contained HTML file per episode: a jinja2 template (package data, autoescaped) filled
with the FinderResult, thumbnails as JPEG data URLs and an inline SVG map per loop."""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING

from finder.errors import ConfigError
from finder.timing import lines

if TYPE_CHECKING:
    from finder.scene.model import Scene
    from finder.state import FinderResult

TEMPLATE = "report.html.j2"
INSTALL_FIX = 'pip install "finder-grounding[report]"'


def require_jinja2():
    """The jinja2 module, or a ConfigError saying how to install it (check this before a run)."""
    try:
        import jinja2
    except ImportError:
        raise ConfigError("an HTML report needs jinja2, which is not installed", INSTALL_FIX) from None
    return jinja2


def _template():
    jinja2 = require_jinja2()
    folder = resources.files("finder.report") / "templates"
    env = jinja2.Environment(
        loader=jinja2.FunctionLoader(lambda name: (folder / name).read_text("utf-8")),
        autoescape=True,
        trim_blocks=True,
        lstrip_blocks=True,
        undefined=jinja2.StrictUndefined,
    )
    env.filters["vec"] = lambda v, nd=2: "(" + ", ".join(f"{x:.{nd}f}" for x in v) + ")" if v else "-"
    env.filters["num"] = lambda x, nd=2: "-" if x is None else f"{x:.{nd}f}"
    env.globals["timing_lines"] = lines  # stages with their parts nested (timings.html.j2)
    return env.get_template(TEMPLATE)


def _check_scene(result: FinderResult, scene: Scene) -> None:
    known = set(scene.frame_indices)
    missing = sorted({f for s in result.trace for f in s.routed_frames} - known)
    if missing:
        raise ConfigError(
            f"the trace routed frames the scene {scene.name!r} does not have (e.g. {missing[:5]})",
            "pass the --scene the trace was made on",
        )


def _distance(a, b) -> float:
    return sum((x - y) ** 2 for x, y in zip(a, b)) ** 0.5


def render_report(result: FinderResult, scene: Scene | None = None, truth_id: int | None = None) -> str:
    """The HTML report of ``result``: summary, then per loop the plan, routed frames with candidates
    drawn, a top-down map, evidence cards, verifications and the judge's decision.

    Without ``scene`` there are no thumbnails and the map shows the candidates alone;
    ``truth_id`` (a ground-truth object id of ``scene``) is marked on the maps.
    """
    from finder.report.thumbs import MAX_THUMBS, loop_thumbnails
    from finder.report.topdown import build_map
    from finder.report.truth import truth_object

    template = _template()
    if scene is not None:
        _check_scene(result, scene)
    truth = truth_object(scene, truth_id)
    loops = []
    for snap in result.trace:
        thumbs, hidden = loop_thumbnails(scene, snap) if scene is not None else ([], 0)
        loops.append({"snap": snap, "thumbs": thumbs, "hidden": hidden, "map": build_map(snap, scene, truth)})
    return template.render(
        result=result,
        loops=loops,
        scene=scene,
        truth=truth,
        truth_id=truth_id,
        max_thumbs=MAX_THUMBS,
        truth_distance=_distance(result.centroid, truth.centroid) if truth and result.centroid else None,
        fallbacks=[(s.loop_index, f) for s in result.trace for f in s.fallbacks],
    )


def write_report(
    path: str | Path, result: FinderResult, scene: Scene | None = None, truth_id: int | None = None
) -> Path:
    """Render the report of ``result`` and write it to ``path``."""
    out = Path(path).expanduser()
    out.write_text(render_report(result, scene, truth_id), encoding="utf-8")
    return out
