"""The ``finder`` command line. Sub-commands live beside the code they drive.

Exit codes (the contract every sub-command keeps, tested through a real subprocess):

- 0: done (``finder find``: the object was found);
- 1: not found (as ``grep`` exits 1 when nothing matched);
- 2: bad input or usage (a missing file, an unknown option, a wrong value);
- 3: an internal or stage error (a model server down, a bug);
- 4: a question to answer (``finder find``: the query fits several objects equally and config
  ``ask`` is "auto"; the question and its numbered options are printed, ``--ask`` reads the answer);
- 130: interrupted (Ctrl-C).

Errors go to stderr as one ``error:`` line and a ``fix:`` line, never a traceback (set
``FINDER_DEBUG=1`` for one). With ``--json`` stdout stays one valid JSON document in
every case: on an error it is ``{"status": "error", "error": {...}}``.
"""

from __future__ import annotations

import json
import os
import sys
import traceback
from pathlib import Path
from typing import TYPE_CHECKING, Optional, Protocol, TypeGuard

import typer

from finder.errors import FinderError, StageError

if TYPE_CHECKING:
    from finder.state import SearchPlan

EXIT_OK, EXIT_NOT_FOUND, EXIT_USAGE, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
EXIT_CLARIFY = 4  # status "needs_clarification" (finder.clarify)

app = typer.Typer(
    help="Finder: find the object a person means in posed RGB-D recordings.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)


_registered = False


def _register_subcommands() -> None:
    """Add the sub-commands to ``app``, once: ``main`` runs many times in one process (tests, a
    service), and each added group would otherwise be added again, every call slower than the last."""
    global _registered
    if _registered:
        return
    _registered = True
    from finder.bench.cli import app as bench_app
    from finder.find_cli import register as register_find
    from finder.harness.cli import app as session_app
    from finder.ingest.cli import register as register_ingest
    from finder.report.cli import register as register_report
    from finder.scene.cli import app as scene_app
    from finder.service.cli import register as register_serve
    from finder.world.cli import app as world_app

    app.add_typer(scene_app, name="scene", help="Inspect and validate RGB-D scenes.")
    app.add_typer(world_app, name="world", help="Generate synthetic household scenes with ground truth.")
    app.add_typer(bench_app, name="bench", help="Object Retrieval benchmark, ablations, noise sweep.")
    app.add_typer(session_app, name="session", help="Harness sessions: task steps and questions with memory.")
    register_find(app)
    register_report(app)
    register_serve(app)
    register_ingest(app)


@app.command("parse")
def parse_command(
    query: str = typer.Argument(..., help="The query, in words (quote it)."),
    as_json: bool = typer.Option(False, "--json", help="Print the SearchPlan as JSON."),
    scene: Optional[Path] = typer.Option(None, "--scene", help="Resolve rooms and floors against this scene."),
    verbose: bool = typer.Option(False, "--verbose", "-v", help="Also show phrases, goals and the WordNet data."),
) -> None:
    """Parse a query into the SearchPlan the rule planner makes (no scene needed)."""
    plan = plan_query(query, scene)
    if as_json:
        typer.echo(plan.model_dump_json(indent=1))
        return
    for line in describe_plan(plan, verbose):
        typer.echo(line)


def plan_query(query: str, scene_path: Path | None = None) -> SearchPlan:
    """The rule planner's first-loop plan for ``query``; without a scene, scopes are room types.
    A query with no object to find, or a room the scene lacks, is bad input (exit 2); so is one
    over the limits of ``finder.limits.check_query``, refused before anything else is loaded."""
    from finder.errors import ConfigError, RequestError
    from finder.limits import check_query

    if not query.strip():
        raise ConfigError("the query is empty", "say what to find, e.g. finder parse 'the towel in the bathroom'")
    check_query(query)  # before the planner, the scene or WordNet load, and before a word is read

    from finder.config import FinderConfig
    from finder.plan.rule_planner import RulePlanner
    from finder.state import FinderRequest, LoopState

    sc = None
    if scene_path is not None:
        from finder.scene import load_scene

        sc = load_scene(scene_path)
    request = FinderRequest(query=query)
    try:
        return RulePlanner().plan(request, LoopState(request=request), sc, FinderConfig())
    except RequestError as e:
        raise ConfigError(e.message, e.fix) from None


def describe_plan(plan: SearchPlan, verbose: bool = False) -> list[str]:
    """Readable lines for a SearchPlan: target, landmarks, ranking, scopes, notes."""
    from finder.language.wordnet import data_dir, missing_reason

    p = plan.primary
    a = p.attributes
    attrs = [f"{f} {getattr(a, f)}" for f in ("color", "size", "material") if getattr(a, f)] + list(a.other)
    attrs += [f"color not {a.not_color}"] if a.not_color else []
    lines = [f"target: {p.name}" + (f" ({'; '.join(attrs)})" if attrs else "")]
    if p.alternatives:
        lines.append(f"  other readings, tried when no {p.name} is seen: {', '.join(p.alternatives)}")
    if p.any_of:
        lines.append(f"  or: {', '.join(p.any_of)} (searched together; any of them may answer)")
    if p.purpose:
        lines.append(
            f"  named by its use: '{p.purpose}' (a label serving it nearly as well answers too; "
            "when none is seen, later loops look for the next serving categories)"
        )
    if p.relation is not None:
        lines.append(f"  relation: {'not ' if p.relation.negated else ''}{p.relation.type} ({p.relation.reference})")
    for s in plan.supports:
        policy = s.support_policy
        how = f"{policy.semantic_type}, {policy.execution_mode}" if policy else ""
        if s.relation is None:
            lines.append(f"landmark: {s.name} - ranking reference [{how}]")
            continue
        rel = ("not " if s.relation.negated else "") + s.relation.type
        count = f", count {s.relation.count}" if s.relation.count else ""
        either = f", or else {s.relation.either}" if s.relation.either else ""
        lines.append(f"landmark: {s.name} - {rel}{count}{either} [{how}]")
    if plan.ranking is not None:
        r = plan.ranking
        extra = (f" to {r.reference}" if r.reference else "") + (f", index {r.index}" if r.index > 1 else "")
        extra += f", group {r.group}" if r.group else ""
        lines.append(f"ranking: {r.form} {r.quantity} {r.order}{extra} ('{r.word}')")
    if plan.group is not None:
        g = plan.group
        size = f", size {g.size}" if g.size else ""
        from finder.evidence.groups import group_gap

        gap = f", chained within {group_gap(g):.1f} m" if g.kind != "only" else ""
        lines.append(f"group: {g.kind}{size}{gap}{'' if g.strict else ', a hint'} ('{g.word}')")
    sp = plan.scope_plan
    hard_rooms = [s.name for s in sp.hard_scopes if s.kind == "room"]
    floors = [s.name for s in sp.hard_scopes if s.kind == "floor"]
    lines.append(
        f"rooms: hard {', '.join(hard_rooms) or 'none'}; soft {', '.join(s.name for s in sp.soft_scopes) or 'none'}"
    )
    if floors:
        lines.append(f"floors: {', '.join(floors)}")
    lines += [f"note: {n}" for n in plan.notes.split("; ") if n]
    if verbose:
        lines += [f"phrases: {t.name}: {', '.join(t.phrases)}" for t in plan.targets]
        lines += [f"goal: {g}" for g in plan.evidence_goals]
        folder = data_dir()
        lines.append(f"wordnet: {folder}" if folder else f"wordnet: {missing_reason()}")
    return lines


class _ClickException(Protocol):
    """What Finder uses of click's ``ClickException`` (typer's bundled copy has the same)."""

    def show(self) -> None: ...
    def format_message(self) -> str: ...


def _is_click_exception(e: BaseException) -> TypeGuard[_ClickException]:
    """A usage error of click, or of the click that typer >= 0.29 bundles as ``typer._click``
    (duck-typed: the two are different classes, and plain ``click`` may not be installed)."""
    return any(c.__name__ == "ClickException" for c in type(e).__mro__) and hasattr(e, "show")


def _is_abort(e: BaseException) -> bool:
    return type(e).__name__ == "Abort"


def _error(message: str, fix: str | None, code: int, as_json: bool) -> int:
    typer.secho(f"error: {message}", fg="red", err=True)
    if fix:
        typer.echo(f"  fix: {fix}", err=True)
    if as_json:
        typer.echo(json.dumps({"status": "error", "error": {"message": message, "fix": fix, "exit_code": code}}))
    return code


def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    as_json = "--json" in args
    _register_subcommands()
    try:
        rv = app(args=args, standalone_mode=False)
    except FinderError as e:
        return _error(e.message, e.fix, EXIT_INTERNAL if isinstance(e, StageError) else EXIT_USAGE, as_json)
    except typer.Exit as e:  # raised, not returned, by typer versions before 0.29
        return int(e.exit_code)
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # `finder ... | head`: the reader left; not an error of ours
        return EXIT_OK
    except Exception as e:
        if _is_click_exception(e):
            e.show()  # typer's own usage message, on stderr
            code = int(getattr(e, "exit_code", EXIT_USAGE))
            if as_json:
                typer.echo(
                    json.dumps(
                        {
                            "status": "error",
                            "error": {"message": e.format_message(), "fix": "see --help", "exit_code": code},
                        }
                    )
                )
            return code
        if _is_abort(e):  # Ctrl-C in click-based typer versions
            typer.echo("interrupted", err=True)
            return EXIT_INTERRUPTED
        if os.environ.get("FINDER_DEBUG"):
            traceback.print_exc()
        return _error(
            f"internal error: {type(e).__name__}: {e}",
            "rerun with FINDER_DEBUG=1 for the traceback and report it",
            EXIT_INTERNAL,
            as_json,
        )
    if rv == EXIT_INTERRUPTED:  # typer >= 0.29 turns Ctrl-C into Exit(130), returned here
        typer.echo("interrupted", err=True)
    return int(rv) if isinstance(rv, int) else EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
