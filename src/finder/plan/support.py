"""Support-target execution: one table from ExecutionMode to when and where a support is detected.

| mode                | detected                                   | frames                        |
|---------------------|--------------------------------------------|-------------------------------|
| global              | with the primary, in its detection pass    | the routed frames             |
| local_after_primary | after the primary's candidates are built   | ``router.support_frames``     |
| conditional         | only when the primary alone is ambiguous   | routed, if > 1 primary        |
| rescue_only         | only when the primary search is failing    | routed, if none or loop > 0   |
| none                | never (also: context-only usage)           | -                             |

Which mode the adaptive rule planner picks: ``finder.plan.support_policy.adaptive_support_policy``.
Every frame detected in a loop, primary and support, counts against ``frame_cap``: the loop
adds a support's frames outside the routed set only while the cap allows.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from finder.state import Candidate, LoopState, SearchPlan, TargetSpec

if TYPE_CHECKING:
    from finder.config import FinderConfig
    from finder.scene import Scene
    from finder.stages import FrameRouter


@dataclass(frozen=True)
class SupportContext:
    """What a mode's frame choice may look at (``primaries`` is empty before the primary is built)."""

    router: FrameRouter
    plan: SearchPlan
    scene: Scene
    state: LoopState
    config: FinderConfig
    routed: list[int]
    primaries: list[Candidate]


@dataclass(frozen=True)
class SupportMode:
    """``with_primary``: detected in the primary's own detection pass, on the routed frames (before
    the primary's candidates exist); otherwise after them. ``frames``: the frames the support is
    detected on this loop ([]: not this loop)."""

    with_primary: bool
    frames: Callable[[SupportContext], list[int]]


def _local(c: SupportContext) -> list[int]:
    return c.router.support_frames(c.plan, c.scene, c.state, c.config, c.primaries)


SUPPORT_MODES: dict[str, SupportMode] = {
    "global": SupportMode(True, lambda c: c.routed),
    "local_after_primary": SupportMode(False, _local),
    "conditional": SupportMode(False, lambda c: c.routed if len(c.primaries) > 1 else []),
    "rescue_only": SupportMode(False, lambda c: c.routed if (not c.primaries or c.state.loop_index > 0) else []),
    "none": SupportMode(False, lambda c: []),
}


def support_mode(target: TargetSpec) -> str:
    """Execution mode of a support target (context-only usage is never detected)."""
    if target.usage == "context_only" or target.support_policy is None:
        return "none"
    return target.support_policy.execution_mode


def support_rule(target: TargetSpec) -> SupportMode:
    """The ``SUPPORT_MODES`` entry of ``target``."""
    return SUPPORT_MODES[support_mode(target)]
