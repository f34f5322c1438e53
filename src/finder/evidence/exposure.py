"""The exposure of a view: how much to brighten its pixels before naming their colour.

A colour name depends on lightness as much as on hue: white and gray, orange and brown, yellow
and olive differ mostly in how light they are. A pixel's lightness is the surface's reflectance
times the light falling on it, so a dim recording (a camera exposed for a window, a house lit by
a lamp) shows a white counter as a gray one and a yellow candle as an olive one. The light is
estimated from the views themselves, at two scales:

- the *recording's* exposure: the median luminance over frames spread over the whole recording;
- the *neighbourhood's* exposure: the same median over the frames within ``LOCAL_S`` seconds of the
  view (``LOCAL_ROWS`` rows without timestamps), which follows a room whose light is off in one
  visit while the rest of the recording is lit.

An indoor view is mostly wall, ceiling and floor, light surfaces as a rule, so its median is read
as a light surface: the gain brings the darker of the two exposures to ``TARGET`` (a light wall's
sRGB luminance). It never darkens (a bright recording is left as it is) and is capped at
``MAX_GAIN`` (a black frame carries no estimate). Frames are measured once per scene (a lazy
per-frame memo on the frame table, shared as a live scene grows).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from finder.errors import FinderError

if TYPE_CHECKING:
    from finder.scene import Scene

TARGET = 210.0  # sRGB luminance a recording's (or a neighbourhood's) median is brought to
MAX_GAIN = 2.5
SCENE_FRAMES = 48  # frames spread over the recording that measure its exposure
LOCAL_S = 12.0  # seconds either side of a view: its neighbourhood
LOCAL_ROWS = 15  # rows either side of a view when the frames carry no timestamps
LOCAL_FRAMES = 9  # frames of the neighbourhood measured
PIXEL_STRIDE = 4  # every 4th pixel of every 4th row is measured
_LUMA = np.array([0.2126, 0.7152, 0.0722])


def frame_exposure(scene: Scene, row: int) -> float | None:
    """Median luminance (sRGB codes, Rec. 709 weights) of the frame at table row ``row``; None
    when its colour image cannot be read. Memoised per scene."""
    memo: dict[int, float | None] = scene.table.derived(("finder.evidence.exposure",), lambda t: {}, lambda v, t, m: v)
    index = int(scene.table.indices[row])
    if index not in memo:
        try:
            rgb = scene.read_image("color", scene.frame(index))  # not through the image cache
        except (FinderError, OSError, ValueError):
            memo[index] = None
        else:
            px = np.asarray(rgb)[::PIXEL_STRIDE, ::PIXEL_STRIDE, :3].reshape(-1, 3)
            memo[index] = float(np.median(px @ _LUMA)) if len(px) else None
    return memo[index]


def _median_over(scene: Scene, rows: np.ndarray, n: int) -> float | None:
    """Median of the exposures of up to ``n`` of ``rows``, evenly spread."""
    if len(rows) > n:
        rows = rows[np.linspace(0, len(rows) - 1, n).round().astype(int)]
    vals = [v for r in rows if (v := frame_exposure(scene, int(r))) is not None]
    return float(np.median(vals)) if vals else None


def scene_exposure(scene: Scene) -> float | None:
    """The recording's exposure (module docstring), once per version of the frame table."""
    return scene.table.derived(
        ("finder.evidence.exposure.scene",), lambda t: _median_over(scene, np.arange(len(t.indices)), SCENE_FRAMES)
    )


def local_exposure(scene: Scene, view: int) -> float | None:
    """The exposure of the frames around frame ``view`` (module docstring)."""
    t = scene.table
    row = t.row_of(view)
    if row < 0:
        return None
    n = len(t.indices)
    if t.has_time[row]:
        ts = np.where(t.has_time[:n], t.timestamps[:n], np.nan)
        rows = np.flatnonzero(np.abs(ts - t.timestamps[row]) <= LOCAL_S)
    else:
        rows = np.arange(max(0, row - LOCAL_ROWS), min(n, row + LOCAL_ROWS + 1))
    return _median_over(scene, rows, LOCAL_FRAMES)


def view_gain(scene: Scene, view: int) -> float:
    """The factor a view's pixels are brightened by before naming (module docstring); 1 when
    nothing can be measured."""
    measured = [e for e in (scene_exposure(scene), local_exposure(scene, view)) if e is not None]
    if not measured:
        return 1.0
    return float(np.clip(TARGET / max(min(measured), 1.0), 1.0, MAX_GAIN))
