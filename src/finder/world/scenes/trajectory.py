"""A camera walk through the apartment, like a person recording with a phone or a robot head.

Per floor the camera tours the door graph depth-first. In each room it stands at the spot
with the most free space and pans a full turn, pitching between about -18 and -34 degrees;
between rooms it turns towards the next waypoint and walks (0.6 m/s, slight head bob)
through the doorway. Waypoints are kept 0.8 m from walls, where no tall furniture stands,
so the camera never enters furniture. The path is continuous in time; frames are sampled
at equal time steps, so rooms get frames in proportion to the time spent in them (one
full pan each, plus the walking). Floors are joined by a cut (stairs are not modelled).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from finder.geometry import camera_pose_look_at
from finder.world.scenes.furniture import Placed
from finder.world.scenes.layout import FLOOR_HEIGHT, Apartment, Door, RoomPlan

WALK = 0.6  # m/s
TURN = np.radians(70.0)  # rad/s while turning towards a waypoint
PAN = np.radians(40.0)  # rad/s while looking around
PITCH_WALK = -18.0  # degrees: eyes on furniture and the floor ahead, not the ceiling


@dataclass
class Segment:
    kind: str  # "pan" | "turn" | "walk"
    floor: int
    p0: np.ndarray
    p1: np.ndarray
    yaw0: float
    yaw1: float
    duration: float


@dataclass
class CameraFrame:
    index: int
    t: float
    pose: np.ndarray  # camera-to-world used for rendering
    room: str
    floor: int
    subposes: list[np.ndarray] | None = None  # poses within the exposure (motion blur)


def best_stop(room: RoomPlan, furniture: list[Placed], margin: float = 0.8) -> np.ndarray:
    """The standing spot with most clearance from furniture, preferring the room's middle."""
    x0, y0, x1, y1 = room.interior
    c = np.array([(x0 + x1) / 2, (y0 + y1) / 2])
    mx, my = min(margin, (x1 - x0) / 2), min(margin, (y1 - y0) / 2)
    xs = np.linspace(x0 + mx, x1 - mx, max(1, int((x1 - x0 - 2 * mx) / 0.15) + 1))
    ys = np.linspace(y0 + my, y1 - my, max(1, int((y1 - y0 - 2 * my) / 0.15) + 1))
    pts = np.stack(np.meshgrid(xs, ys), -1).reshape(-1, 2)
    clear = np.full(len(pts), 2.0)
    for p in furniture:
        if p.room == room.name and p.category != "rug" and p.lo[2] < room.z0 + 2.0:
            gap = np.maximum(np.maximum(p.lo[:2] - pts, pts - p.hi[:2]), 0.0)
            clear = np.minimum(clear, np.linalg.norm(gap, axis=1))
    half = max(np.linalg.norm([x1 - x0, y1 - y0]) / 2, 1e-6)
    score = np.minimum(clear, 0.9) - 0.3 * np.linalg.norm(pts - c, axis=1) / half
    return pts[int(np.argmax(score))]


def _tour(apt: Apartment, floor: int, rng) -> list[tuple[str, Door | None]]:
    """Depth-first walk over the door graph: [(room, door used to get there or None), ...]."""
    rooms = [r for r in apt.rooms if r.floor == floor]
    start = next(
        (r for r in rooms if r.category == "hallway"), next((r for r in rooms if r.category == "living room"), rooms[0])
    )
    seen: set[str] = set()
    out: list[tuple[str, Door | None]] = []

    def visit(room: RoomPlan, via: Door | None):
        seen.add(room.name)
        out.append((room.name, via))
        doors = sorted(room.doors, key=lambda d: d.rooms)
        for i in rng.permutation(len(doors)):
            d = doors[int(i)]
            other = d.rooms[1] if d.rooms[0] == room.name else d.rooms[0]
            if other not in seen:
                visit(apt.room(other), d)
                out.append((room.name, d))  # walk back through the same door

    visit(start, None)
    return out


def _wrap(a: float) -> float:
    return (a + np.pi) % (2 * np.pi) - np.pi


def plan_segments(apt: Apartment, furniture: list[Placed], rng: np.random.Generator) -> list[Segment]:
    segs: list[Segment] = []
    for floor in sorted(apt.outline):
        stops = {r.name: best_stop(r, furniture) for r in apt.rooms if r.floor == floor}
        tour = _tour(apt, floor, rng)
        pos, yaw, panned = None, float(rng.uniform(-np.pi, np.pi)), set()

        def go(target, pos, yaw):
            target = np.asarray(target, dtype=float)
            step = target - pos
            dist = float(np.linalg.norm(step))
            if dist < 1e-3:
                return pos, yaw
            heading = float(np.arctan2(step[1], step[0]))
            turn = _wrap(heading - yaw)
            if abs(turn) > 1e-3:
                segs.append(Segment("turn", floor, pos, pos, yaw, yaw + turn, abs(turn) / TURN))
            segs.append(Segment("walk", floor, pos, target, yaw + turn, yaw + turn, dist / WALK))
            return target, yaw + turn

        for name, door in tour:
            room = apt.room(name)
            if pos is None:
                pos = stops[name]
            else:
                assert door is not None  # only the tour's first stop is reached without a door
                prev = apt.room(door.rooms[0] if door.rooms[1] == name else door.rooms[1])
                for wp in (prev.door_front(door), door.center, room.door_front(door)):
                    pos, yaw = go(wp, pos, yaw)
                pos, yaw = go(stops[name], pos, yaw)
            if name not in panned:
                panned.add(name)
                sweep = 2 * np.pi * (1 if rng.uniform() < 0.5 else -1)
                segs.append(Segment("pan", floor, pos, pos, yaw, yaw + sweep, abs(sweep) / PAN))
                yaw += sweep
    return segs


def _state(seg: Segment, s: float, height: float) -> tuple[np.ndarray, float, float]:
    """(eye xyz, yaw, pitch degrees) at fraction s of a segment."""
    p = seg.p0 + (seg.p1 - seg.p0) * s
    yaw = seg.yaw0 + (seg.yaw1 - seg.yaw0) * s
    z = seg.floor * FLOOR_HEIGHT + height
    if seg.kind == "walk":
        z += 0.015 * np.sin(2 * np.pi * np.linalg.norm(seg.p1 - seg.p0) * s / 0.7)
        pitch = PITCH_WALK
    elif seg.kind == "pan":
        pitch = PITCH_WALK - 16.0 * np.sin(2 * np.pi * s) ** 2  # two nods per turn
    else:
        pitch = PITCH_WALK
    return np.array([p[0], p[1], z]), yaw, pitch


def pose_at(segs: list[Segment], ends: np.ndarray, t: float, height: float) -> tuple[np.ndarray, int]:
    i = min(int(np.searchsorted(ends, t, side="right")), len(segs) - 1)
    seg = segs[i]
    start = ends[i] - seg.duration
    s = 0.0 if seg.duration <= 0 else float(np.clip((t - start) / seg.duration, 0.0, 1.0))
    eye, yaw, pitch = _state(seg, s, height)
    pr = np.radians(pitch)
    fwd = np.array([np.cos(pr) * np.cos(yaw), np.cos(pr) * np.sin(yaw), np.sin(pr)])
    return camera_pose_look_at(eye, eye + fwd, (0.0, 0.0, 1.0)), seg.floor


def room_at(apt: Apartment, xy: np.ndarray, floor: int) -> str:
    best, best_d = None, np.inf
    for r in apt.rooms:
        if r.floor != floor:
            continue
        x0, y0, x1, y1 = r.rect
        d = float(np.linalg.norm(np.maximum(np.maximum([x0 - xy[0], y0 - xy[1]], [xy[0] - x1, xy[1] - y1]), 0)))
        if d < best_d - 1e-9:
            best, best_d = r.name, d
    assert best is not None, f"no room on floor {floor}"
    return best


def plan_frames(
    apt: Apartment,
    furniture: list[Placed],
    n_frames: int,
    height: float,
    rng: np.random.Generator,
    exposure: float = 0.0,
    n_sub: int = 4,
) -> list[CameraFrame]:
    """``n_frames`` camera frames at equal time steps along the tour (see module docstring)."""
    segs = plan_segments(apt, furniture, rng)
    ends = np.cumsum([s.duration for s in segs])
    total = float(ends[-1])
    frames = []
    for i in range(n_frames):
        t = (i + 0.5) * total / n_frames
        pose, floor = pose_at(segs, ends, t, height)
        subs = None
        if exposure > 0:
            subs = [
                pose_at(segs, ends, float(np.clip(t + o, 0, total)), height)[0]
                for o in np.linspace(-exposure / 2, exposure / 2, n_sub)
            ]
        frames.append(CameraFrame(i, round(t, 4), pose, room_at(apt, pose[:2, 3], floor), floor, subs))
    return frames
