"""SG3D-style task chains with back-references, and their ground truth.

A chain is 3-5 ordered steps of one household task; every chain refers back at least once:
"pick it up again" (the object held), "pick up the mug on it" (the surface of the step
before), "go back to the same desk" (an object of an earlier step), "put it back where it was"
(the place an object was taken from). Each step names its target (``target_id``, ``valid_ids``)
and the box a predicted position must fall in (``gt_box``: the target's box; for "where it
was", the box of the object where it was first found). Step ``kind`` says how the step refers:
``describe`` (a full description), ``pronoun``, ``support_ref``, ``same`` or ``where_it_was``.

Only objects that never change during the recording are used (in a day scene of
:mod:`finder.world.days.visits`, moved, added and removed objects are left out), so the ground truth is
one box per step. Chains are written to ``chains.jsonl`` beside ``queries.jsonl``.
"""

from __future__ import annotations

import random
from typing import Literal

from pydantic import BaseModel, ConfigDict

from finder.scene.model import Scene
from finder.world.queries.qc import QCConfig

# "other" ("the other one") and "used_earlier" ("the mug I used this morning"): the errands of
# finder.world.days.errands (chain version 2)
StepKind = Literal["describe", "pronoun", "support_ref", "same", "where_it_was", "other", "used_earlier"]
CHAINS_FILE = "chains.jsonl"
CHAIN_VERSION = 1
SURFACE_CATS = {"table", "coffee table", "dining table", "desk", "counter", "kitchen counter", "nightstand", "shelf"}


class ChainStep(BaseModel):
    model_config = ConfigDict(extra="forbid")
    step: int
    instruction: str  # "pick up the red mug in the kitchen"
    kind: StepKind = "describe"
    refers_to: int | None = None  # the earlier step a back-reference points at
    target_id: int
    valid_ids: list[int]
    gt_box: tuple[tuple[float, float, float], tuple[float, float, float]]  # (min, max) corners
    category: str = ""


class Chain(BaseModel):
    """An ordered chain of object-grounded steps with back-references."""

    model_config = ConfigDict(extra="forbid")
    id: str
    scene: str
    task: str
    steps: list[ChainStep]

    @property
    def backrefs(self) -> int:
        return sum(s.kind != "describe" for s in self.steps)


def changed_ids(scene: Scene) -> set[int]:
    """Objects moved, added or removed during the recording (none in a static scene)."""
    out: set[int] = set()
    for ch in scene.day.changes if scene.day is not None else []:
        out |= {int(m["id"]) for m in ch.moved}
        out |= {int(i) for i in ch.removed} | {int(i) for i in ch.added}
    return out


def generate_chains(scene: Scene, seed: int = 0, n_chains: int = 8, qc: QCConfig | None = None) -> list[Chain]:
    """Up to ``n_chains`` chains over the unchanged, well-visible objects of ``scene``."""
    m = _ChainMaker(scene, seed, qc or QCConfig())
    g, rng = m.g, m.rng
    # prefer objects whose category repeats: "the same mug" is then not answered by the category alone
    small = m.small
    rng.shuffle(small)
    small.sort(key=lambda i: -min(m.per_cat[g.objects[i].category], 3))
    chains: list[Chain] = []
    used: set[int] = set()
    templates = ["tidy", "inspect", "again"]
    for x in small:
        if len(chains) >= n_chains:
            break
        if x in used:
            continue
        xo = g.objects[x]
        kind = templates[len(chains) % len(templates)]
        others = [z for z in m.surfaces if z != xo.support]
        rng.shuffle(others)
        dz = next(((z, d) for z in others if (d := m.desc(z, "hard"))), None)
        if dz is None:
            continue
        z, (ztext, zvalid) = dz
        make = m.tidy if kind == "tidy" else m.inspect if kind == "inspect" else m.again
        steps = make(x, z, ztext, zvalid)
        if steps is None:
            continue
        used.add(x)
        chains.append(Chain(id=f"{scene.name}-c{len(chains):03d}", scene=scene.name, task=kind, steps=steps))
    return chains


class _ChainMaker:
    """The objects ``generate_chains`` may use, their descriptions and the steps of each task."""

    def __init__(self, scene: Scene, seed: int, qc: QCConfig):
        from finder.world.queries.basic import _Writer

        self.w = w = _Writer(scene, seed, qc)
        self.g = g = w.graph
        self.rng = random.Random(f"chains:{seed}:{scene.name}")
        skip = changed_ids(scene)
        ok = {i for i in g.objects if i not in skip and w.vis.get(i) and w.vis[i].n_views >= w.qc.min_views}
        self.ok = ok
        self.small = sorted(i for i in ok if g.objects[i].kind == "object")
        self.surfaces = sorted(
            i for i in ok if g.objects[i].kind == "furniture" and g.objects[i].category in SURFACE_CATS
        )
        self.furniture = sorted(i for i in ok if g.objects[i].kind == "furniture")
        self.per_cat: dict[str, int] = {}
        for o in g.objects.values():
            self.per_cat[o.category] = self.per_cat.get(o.category, 0) + 1

    def box(self, i: int):
        o = self.g.objects[i]
        return (tuple(o.bbox_min), tuple(o.bbox_max))

    def desc(self, i: int, split: str) -> tuple[str, list[int]] | None:
        for sp in (split, "hard" if split == "simple" else "simple"):
            chosen, _ = self.w.best(i, sp)
            if chosen:
                cand, valid, _sup = chosen
                return cand.text.removeprefix("the "), valid
        return None

    def step(
        self, k: int, text: str, kind: StepKind, t: int, valid: list[int], ref: int | None = None, gt=None
    ) -> ChainStep:
        return ChainStep(
            step=k,
            instruction=text,
            kind=kind,
            refers_to=ref,
            target_id=t,
            valid_ids=valid,
            gt_box=gt or self.box(t),
            category=self.g.objects[t].category,
        )

    def tidy(self, x: int, z: int, ztext: str, zvalid: list[int]) -> list[ChainStep] | None:
        """Pick x up, put it on z, pick it up again, put it back."""
        dx = self.desc(x, "simple")
        if dx is None:
            return None
        step = self.step
        return [
            step(1, f"pick up the {dx[0]}", "describe", x, dx[1]),
            step(2, f"put it on the {ztext}", "describe", z, zvalid),
            step(3, "pick it up again", "pronoun", x, [x], ref=1),
            step(4, "put it back where it was", "where_it_was", x, [x], ref=1),
        ]

    def inspect(self, x: int, z: int, ztext: str, zvalid: list[int]) -> list[ChainStep] | None:
        """Go to x's support y, pick x up (named by y), take it to z, back to y, put it back."""
        xo = self.g.objects[x]
        y = xo.support
        if y is None or y not in self.ok or xo.support_relation != "on":
            return None
        same_on_y = [o for o in self.g.objects.values() if o.support == y and o.category == xo.category]
        dy = self.desc(y, "simple")
        if dy is None or len(same_on_y) != 1:
            return None
        ycat = self.g.objects[y].category
        step = self.step
        return [
            step(1, f"go to the {dy[0]}", "describe", y, dy[1]),
            step(2, f"pick up the {xo.category} on it", "support_ref", x, [x], ref=1),
            step(3, f"take it to the {ztext}", "describe", z, zvalid),
            step(4, f"go back to the same {ycat}", "same", y, [y], ref=1),
            step(5, "put it back where it was", "where_it_was", x, [x], ref=2),
        ]

    def again(self, x: int, z: int, ztext: str, zvalid: list[int]) -> list[ChainStep] | None:
        """Find x, go to another piece of furniture, pick up the same x again."""
        xo = self.g.objects[x]
        dx = self.desc(x, "simple")
        wpool = [f for f in self.furniture if f not in (x, xo.support, z)]
        self.rng.shuffle(wpool)
        dw = next(((f, d) for f in wpool[:6] if (d := self.desc(f, "simple"))), None)
        if dx is None or dw is None:
            return None
        f, (wtext, wvalid) = dw
        step = self.step
        return [
            step(1, f"find the {dx[0]}", "describe", x, dx[1]),
            step(2, f"go to the {wtext}", "describe", f, wvalid),
            step(3, f"pick up the same {xo.category} again", "same", x, [x], ref=1),
        ]


def read_chains(path) -> list[Chain]:
    from finder.world.queries.basic import read_jsonl

    return read_jsonl(path, Chain)
