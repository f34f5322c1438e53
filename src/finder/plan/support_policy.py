"""The adaptive support policy: how and when the rule planner has a landmark detected
(``finder.plan.support`` runs the modes)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from finder.language import lexicon as L
from finder.language import relations as R
from finder.language import vocab as V
from finder.plan.parse import ParsedTarget
from finder.state import (
    ExecutionMode,
    SemanticType,
    TargetAttributes,
    TargetUsage,
)

if TYPE_CHECKING:
    pass


VERIFIER_USAGE: TargetUsage = "disambiguate"


def adaptive_support_policy(
    support: ParsedTarget, primary: ParsedTarget | None, memory: float | None, with_relation: bool = True
) -> tuple[SemanticType, ExecutionMode, TargetUsage, float]:
    """(semantic type, execution mode, usage, expected value) of a support under the adaptive policy.

    | case                                                         | mode                |
    |--------------------------------------------------------------|---------------------|
    | position remembered (resolved object, memory hint)           | none (memory anchor)|
    | anchor relation (on/under/inside/above), large support       | global              |
    | anchor relation, small support; counts; ranking references   | local_after_primary |
    | negated relation ("not on the table", "far from the sofa")   | local_after_primary |
    | proximity relation, attribute-marked small primary, large    | rescue_only         |
    | support ("the blue mug near the sofa")                       |                     |
    | proximity relation, attribute-marked primary, other support  | conditional         |
    | any other relation                                           | local_after_primary |

    A negation is checked around each candidate (the landmark found next to one rules it out).
    conditional: detected (on the routed frames) only when several primary candidates compete,
    since an attribute-marked target usually needs no anchor; rescue_only: the
    attribute singles the target out, so the large support is detected only when the small
    primary's search is failing (no primary candidate, or a later loop), and its candidates then
    route the next loop to the support's neighbourhood (``ScopeRouter``: "rescue").
    """
    rel = support.relation or "near"
    cat = V.category(support.name)
    detect = cat.detectability if cat else 0.5
    pcat = V.category(primary.name) if primary is not None else None
    p_detect = pcat.detectability if pcat else 0.5
    attrs = primary.attributes if primary is not None else TargetAttributes()
    marked = bool(attrs.color or attrs.size or attrs.material)  # the target carries its own cue
    if memory is not None:  # position known from the session: a memory anchor, nothing to detect
        return "memory", "none", "memory_anchor", 0.4 + 0.5 * memory
    if not with_relation:  # a ranking's landmark must be measured near the candidates
        return "verifier", "local_after_primary", VERIFIER_USAGE, 0.3 + 0.3 * detect
    if rel == "same_room":  # anywhere in the candidate's room: looked for with the primary, not near it
        return "anchor", "global", "detect", 0.5 + 0.4 * detect
    if support.negated:  # the landmark is what rules candidates out: look for it around each of them
        return "verifier", "local_after_primary", VERIFIER_USAGE, 0.3 + 0.3 * detect
    if rel in L.ANCHOR_RELATIONS:
        # large furniture is found from afar, so a global pass pays; small anchors only near candidates
        mode: ExecutionMode = "global" if detect >= 0.8 and not support.count else "local_after_primary"
        return "anchor", mode, "detect", 0.5 + 0.4 * detect
    if rel in R.PROXIMITY and not support.count and marked:
        if p_detect < 0.6 and detect >= 0.8:
            return "anchor", "rescue_only", "detect", 0.4 + 0.3 * detect
        return "verifier", "conditional", VERIFIER_USAGE, 0.3 + 0.2 * detect
    return "verifier", "local_after_primary", VERIFIER_USAGE, 0.3 + 0.3 * detect
