"""``finder demo --tasks``: a task chain and two questions on a scene, step by step."""

from __future__ import annotations

from pathlib import Path

from rich.console import Console
from rich.markup import escape


def run_task_demo(path: Path, preset_name: str = "adaptive", console: Console | None = None) -> int:
    """Run the scene's first task chain (generated from its ground truth) and two questions;
    print what the harness injected and what the loop found. Returns correct steps + answers."""
    from finder.api import Finder
    from finder.harness.answers import correct
    from finder.harness.qa import answer_question
    from finder.harness.sequential import inside_box, run_chain
    from finder.harness.session import Session
    from finder.scene import load_scene
    from finder.world.days.chains import generate_chains
    from finder.world.days.questions import generate_questions

    con = console or Console(highlight=False)
    sc = load_scene(path)
    finder = Finder(preset_name)
    chains = generate_chains(sc, 0, 3)
    chain = next((c for c in chains if c.task == "inspect"), chains[0] if chains else None)
    good = 0
    session = Session(scene=sc.name)
    if chain is not None:
        con.rule(escape(f"task chain {chain.id}: {chain.task} ({len(chain.steps)} steps)"))

        def show(sr, ctx, res) -> None:
            con.print(f"[bold]step {sr.step}[/bold]: {escape(sr.instruction)!s}")
            con.print(f"  harness: query {escape(repr(ctx.query))}, reference {ctx.reference}")
            for note in ctx.notes:
                con.print(f"    resolved {escape(note)}")
            for k, v in sr.injected.items():
                con.print(f"    injected {k}: {escape(str(v))}")
            if res is not None and res.trace:
                p = res.trace[0].plan
                sup = ", ".join(
                    f"{s.name} [{s.support_policy.execution_mode if s.support_policy else '-'}]" for s in p.supports
                )
                con.print(f"  loop: primary {escape(p.primary.name)}" + (f", supports {escape(sup)}" if sup else ""))
            pos = ", ".join(f"{v:.2f}" for v in sr.position) if sr.position else "-"
            con.print(f"  -> {sr.status}: {escape(str(sr.label))} at ({pos}) in {sr.room}; {escape(sr.reason[:110])}")

        res = run_chain(
            finder, sc, [s.instruction for s in chain.steps], session=session, task=chain.task, on_step=show
        )
        for st, r in zip(chain.steps, res):
            ok = inside_box(r.position, *st.gt_box)
            good += ok
            con.print(
                f"  step {st.step} ground truth: {st.category} #{st.target_id} -> "
                + ("[green]correct[/green]" if ok else "[red]wrong[/red]")
            )
    qs = generate_questions(sc, 0, 1)
    picks = [q for q in qs if q.kind == "when_last_seen"][:1] + [q for q in qs if q.kind in ("color", "which_room")][:1]
    clock0 = sc.day.start_clock if sc.day is not None else None
    for q in picks:
        con.rule(escape(f"question: {q.question}"))

        def show_req(req, res) -> None:
            tw = req.time_window
            con.print(
                f"  request {escape(repr(req.query))}: mentioned {req.mentioned_entities}"
                + (f", time window [{tw.start:.0f}, {tw.end:.0f}] s ({escape(tw.reason)})" if tw else "")
                + f" -> {res.status}"
                + (f" {res.label} (seen {res.first_seen}..{res.last_seen} s)" if res.status == "found" else "")
            )

        a = answer_question(finder, sc, q.question, session=session, on_request=show_req)
        ok = correct(a, q)
        good += ok
        truth = q.answer if q.answer_type != "time" else f"{q.time:.1f} s"
        con.print(
            f"  answer ({a.type}): {escape(a.text(clock0))}; ground truth {escape(str(truth))} -> "
            + ("[green]correct[/green]" if ok else "[red]wrong[/red]")
        )
    con.rule()
    con.print(f"session: {len(session.history)} resolved objects, mentioned {', '.join(session.mentioned_entities)}")
    return good
