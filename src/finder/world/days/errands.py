"""A person's errands over a day: task chains of 3 to 8 steps (chain version 2), with ground truth.

Each errand is drawn long (6 to 8 steps) and cut to a length drawn from 3 up (keeping at least one
back-reference). Errands pick things up, carry them, put them back, and refer back as people do:

- ``swap``: pick up one of two objects of a category, then "the other one" (``other``: the second
  object of that category; only categories with exactly two objects in the whole recording);
- ``morning``: pick something up, put it somewhere, go elsewhere, then "the mug I used this
  morning" (``used_earlier``: the object of the earlier step);
- ``errand``: go to a surface, pick up the thing on it, carry it, go back to the same surface, put
  it back where it was, pick it up again, take it elsewhere.

The wording of every step is drawn from several phrasings here; the harness reads them without
these templates. A step's description fits its target alone (its ``valid_ids`` is the target). As in :mod:`finder.world.days.chains`, only objects that never change during the
recording are used, so each step's ground truth is one box.
"""

from __future__ import annotations

from finder.scene.model import Scene
from finder.world.days.chains import Chain, ChainStep, _ChainMaker
from finder.world.queries.qc import QCConfig

ERRAND_VERSION = 2  # chains.jsonl of a suite with tasks_version 2
MIN_STEPS, MAX_STEPS = 3, 8

PICK = ["pick up the {}", "grab the {}", "take the {}"]
PUT = ["put it on the {}", "place it on the {}", "carry it to the {}", "take it to the {}"]
GO = ["go to the {}", "walk over to the {}", "head to the {}"]
AGAIN = ["pick it up again", "grab it again", "pick it back up"]
BACK = ["put it back where it was", "return it to where it was", "put it back where it had been"]
SAME = ["go back to the same {}", "return to the same {}"]
OTHER = ["no, the other {} instead", "pick up the other {}", "not that one, the other {}"]
EARLIER = ["pick up the {} I used this morning", "bring me the {} I had earlier", "get the {} I used before"]
ON_IT = ["pick up the {} on it", "take the {} on it"]


def generate_errands(scene: Scene, seed: int = 0, n_chains: int = 8, qc: QCConfig | None = None) -> list[Chain]:
    """Up to ``n_chains`` errands over the unchanged, well-visible objects of ``scene``."""
    m = _Errands(scene, seed, qc or QCConfig())
    rng = m.rng
    small = list(m.small)
    rng.shuffle(small)
    chains: list[Chain] = []
    used: set[int] = set()
    kinds = ["swap", "errand", "morning"]
    failed: set[str] = set()
    while len(chains) < n_chains and len(failed) < len(kinds):
        k0 = len(chains) % len(kinds)
        for kind in kinds[k0:] + kinds[:k0]:  # this slot's kind first, then the others
            steps = None if kind in failed else m.make(kind, [x for x in small if x not in used])
            if steps:
                break
            failed.add(kind)
        if not steps:
            break
        used |= {s.target_id for s in steps}
        chains.append(Chain(id=f"{scene.name}-c{len(chains):03d}", scene=scene.name, task=kind, steps=m.cut(steps)))
    return chains


class _Errands(_ChainMaker):
    """``_ChainMaker``'s objects and descriptions, with the errands' steps."""

    def __init__(self, scene: Scene, seed: int, qc: QCConfig):
        super().__init__(scene, seed, qc)
        self.rng.seed(f"errands:{seed}:{scene.name}")
        cats: dict[str, list[int]] = {}
        for o in scene.objects:
            if o.kind == "object":
                cats.setdefault(o.category, []).append(o.id)
        self.pairs = {c: ids for c, ids in cats.items() if len(ids) == 2 and all(i in self.small for i in ids)}

    def desc(self, i: int, split: str) -> tuple[str, list[int]] | None:
        """A description that singles out object ``i`` alone (``_ChainMaker.desc`` may give one that
        fits several objects, while a step is scored against its target's box only)."""
        from finder.world.queries.basic import check_query

        w = self.w
        for sp in (split, "hard" if split == "simple" else "simple"):
            alone = [
                c
                for c in w.candidates(i, sp)
                if (chk := check_query(c.pred, i, sp, w.graph, w.vis, w.avis))[0] is None and list(chk[1]) == [i]
            ]
            if alone:
                c = min(alone, key=lambda c: c.parts + 0.5 * self.rng.random())
                return c.text.removeprefix("the "), [i]
        return None

    def say(self, options: list[str], *words: str) -> str:
        return options[self.rng.randrange(len(options))].format(*words)

    def cut(self, steps: list[ChainStep]) -> list[ChainStep]:
        """The first ``L`` steps (``L`` from 3 up) that still hold a back-reference."""
        ok = [k for k in range(MIN_STEPS, len(steps) + 1) if any(s.kind != "describe" for s in steps[:k])]
        return steps[: self.rng.choice(ok)] if ok else steps

    def place(self, avoid: set[int]) -> tuple[int, str, list[int]] | None:
        """A surface (not in ``avoid``) and its description."""
        pool = [z for z in self.surfaces if z not in avoid]
        self.rng.shuffle(pool)
        return next(((z, *d) for z in pool[:8] if (d := self.desc(z, "hard"))), None)

    def make(self, kind: str, free: list[int]) -> list[ChainStep] | None:
        if kind == "swap":
            return self.swap(free)
        for x in free[:24]:
            steps = self.morning(x) if kind == "morning" else self.errand(x)
            if steps:
                return steps
        return None

    def swap(self, free: list[int]) -> list[ChainStep] | None:
        """Pick up one of a pair, then the other one, carry it, put it back, pick it up again."""
        for cat, (a, b) in sorted(self.pairs.items()):
            if a not in free or b not in free:
                continue
            x, y = (a, b) if self.rng.random() < 0.5 else (b, a)
            dx, z = self.desc(x, "simple"), self.place({self.g.objects[y].support or -1})
            if dx is None or z is None:
                continue
            other = self.say(OTHER, cat)
            if self.rng.random() < 0.3:
                other = "not that one, the other one"
            st = self.step
            return [
                st(1, self.say(PICK, dx[0]), "describe", x, dx[1]),
                st(2, other, "other", y, [y], ref=1),
                st(3, self.say(PUT, z[1]), "describe", z[0], z[2]),
                st(4, self.say(AGAIN), "pronoun", y, [y], ref=2),
                st(5, self.say(BACK), "where_it_was", y, [y], ref=2),
                st(6, self.say(GO, z[1]), "describe", z[0], z[2]),
            ]
        return None

    def morning(self, x: int) -> list[ChainStep] | None:
        """Pick x up, put it somewhere, go elsewhere, then the x "I used this morning"."""
        xo = self.g.objects[x]
        dx = self.desc(x, "simple")
        z = self.place({xo.support or -1})
        w = self.place({xo.support or -1, z[0]}) if z is not None else None
        if dx is None or z is None or w is None:
            return None
        st = self.step
        return [
            st(1, self.say(PICK, dx[0]), "describe", x, dx[1]),
            st(2, self.say(PUT, z[1]), "describe", z[0], z[2]),
            st(3, self.say(GO, w[1]), "describe", w[0], w[2]),
            st(4, self.say(EARLIER, xo.category), "used_earlier", x, [x], ref=1),
            st(5, self.say(BACK), "where_it_was", x, [x], ref=1),
            st(6, self.say(GO, z[1]), "describe", z[0], z[2]),
            st(7, self.say(AGAIN), "pronoun", x, [x], ref=4),
        ]

    def errand(self, x: int) -> list[ChainStep] | None:
        """Go to x's support, take x on it, carry it, go back to the same support, put it back,
        pick it up again, take it elsewhere."""
        xo = self.g.objects[x]
        y = xo.support
        if y is None or y not in self.ok or xo.support_relation != "on":
            return None
        if sum(o.support == y and o.category == xo.category for o in self.g.objects.values()) != 1:
            return None
        dy, z = self.desc(y, "simple"), self.place({y})
        w = self.place({y, z[0]}) if z is not None else None
        if dy is None or z is None or w is None:
            return None
        st = self.step
        return [
            st(1, self.say(GO, dy[0]), "describe", y, dy[1]),
            st(2, self.say(ON_IT, xo.category), "support_ref", x, [x], ref=1),
            st(3, self.say(PUT, z[1]), "describe", z[0], z[2]),
            st(4, self.say(SAME, self.g.objects[y].category), "same", y, [y], ref=1),
            st(5, self.say(BACK), "where_it_was", x, [x], ref=2),
            st(6, self.say(AGAIN), "pronoun", x, [x], ref=2),
            st(7, self.say(PUT, w[1]), "describe", w[0], w[2]),
            st(8, self.say(SAME, self.g.objects[y].category), "same", y, [y], ref=1),
        ]
