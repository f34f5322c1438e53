"""See what the loop did: a self-contained HTML report of an episode and a Rerun recording.

``render_report(result, scene=None, truth_id=None) -> str`` is the public entry point (the
HTML of one FinderResult). Importing this package imports neither jinja2 nor rerun: both
are optional extras (``finder-grounding[report]``, ``finder-grounding[viz]``), imported
when a report or a recording is made.
"""

from __future__ import annotations

from finder.report.html import render_report, require_jinja2, write_report
from finder.report.truth import truth_from_queries

__all__ = ["render_report", "require_jinja2", "truth_from_queries", "write_report"]
