"""Images for VLM prompts: data-URL encoding with downscaling, and candidate boxes drawn on frames.

The paper's verifier sees *full-frame* scene views with the candidate's box overlaid,
never crops (Appendix D, "Candidate Visual-Verification Prompt"). The box is the
candidate's 3D axis-aligned box projected into the view: its 8 corners go through the
frame's camera-to-world pose (OpenCV axes) and the colour intrinsics, and the 2D box is
their bounding rectangle, clipped to the image.
"""

from __future__ import annotations

import base64
import io
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from PIL import Image, ImageDraw

from finder.geometry import project

if TYPE_CHECKING:
    from finder.scene.model import Intrinsics

BOX_COLOUR = (255, 0, 255)  # magenta: rare in indoor scenes, so the overlay stands out


def _as_rgb(rgb: np.ndarray) -> np.ndarray:
    a = np.asarray(rgb)
    if a.ndim == 2:
        a = np.stack([a] * 3, axis=-1)
    if a.ndim != 3 or a.shape[2] not in (3, 4):
        raise ValueError(f"expected an (H, W, 3) RGB image, got shape {a.shape}")
    if a.dtype != np.uint8:
        a = np.clip(a, 0, 255).astype(np.uint8)
    return a[..., :3]


def downscale(rgb: np.ndarray, max_side: int) -> Image.Image:
    """A PIL image whose longer side is at most ``max_side`` (aspect kept; never upscaled)."""
    img = Image.fromarray(_as_rgb(rgb))
    w, h = img.size
    s = max(w, h)
    if max_side > 0 and s > max_side:
        img = img.resize((max(1, round(w * max_side / s)), max(1, round(h * max_side / s))), Image.Resampling.BILINEAR)
    return img


def encode_data_url(rgb: np.ndarray, max_side: int = 1024, fmt: str = "jpeg", quality: int = 85) -> str:
    """``data:image/jpeg;base64,...`` (or png) of the image downscaled to ``max_side``."""
    fmt = fmt.lower()
    if fmt not in ("jpeg", "jpg", "png"):
        raise ValueError(f"image_format must be 'jpeg' or 'png', got {fmt!r}")
    img = downscale(rgb, max_side)
    buf = io.BytesIO()
    if fmt == "png":
        img.save(buf, format="PNG", optimize=True)
        mime = "png"
    else:
        img.save(buf, format="JPEG", quality=int(quality))
        mime = "jpeg"
    return f"data:image/{mime};base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def decode_data_url(url: str) -> np.ndarray:
    """Inverse of ``encode_data_url`` (for tests and debugging)."""
    head, _, data = url.partition(",")
    if not head.startswith("data:image/") or ";base64" not in head:
        raise ValueError(f"not a base64 image data URL: {url[:40]!r}")
    return np.asarray(Image.open(io.BytesIO(base64.b64decode(data))).convert("RGB"))


def aabb_corners(bmin: Sequence[float] | np.ndarray, bmax: Sequence[float] | np.ndarray) -> np.ndarray:
    return np.array(
        [[x, y, z] for x in (bmin[0], bmax[0]) for y in (bmin[1], bmax[1]) for z in (bmin[2], bmax[2])],
        dtype=np.float64,
    )


def project_aabb(
    bmin: Sequence[float] | np.ndarray, bmax: Sequence[float] | np.ndarray, K: Intrinsics, pose: np.ndarray
) -> tuple[int, int, int, int] | None:
    """Pixel box (x0, y0, x1, y1), exclusive max, of a world AABB in a view; None if not in view.

    Corners behind the camera are left out (the box is then the visible part's hull,
    an under-estimate only for boxes straddling the image plane).
    """
    uv, z = project(aabb_corners(bmin, bmax), K, pose)
    ok = z > 1e-6
    if not ok.any():
        return None
    u, v = uv[ok, 0], uv[ok, 1]
    x0, x1 = max(0.0, float(np.floor(u.min()))), min(float(K.width), float(np.ceil(u.max())) + 1)
    y0, y1 = max(0.0, float(np.floor(v.min()))), min(float(K.height), float(np.ceil(v.max())) + 1)
    if x1 <= x0 or y1 <= y0:
        return None
    return int(x0), int(y0), int(x1), int(y1)


def draw_box(
    rgb: np.ndarray, box: tuple[int, int, int, int] | None, label: str = "", colour: tuple[int, int, int] = BOX_COLOUR
) -> np.ndarray:
    """A copy of the full frame with ``box`` outlined (line width ~0.5% of the image) and labelled."""
    img = Image.fromarray(_as_rgb(rgb).copy())
    if box is not None:
        d = ImageDraw.Draw(img)
        w = max(2, round(max(img.size) / 200))
        x0, y0, x1, y1 = box
        d.rectangle([x0, y0, max(x0, x1 - 1), max(y0, y1 - 1)], outline=colour, width=w)
        if label:
            ty = y0 - 12 if y0 >= 12 else min(y1, img.size[1] - 12)
            tw = 6 * len(label) + 4
            d.rectangle([x0, ty, x0 + tw, ty + 11], fill=colour)
            d.text((x0 + 2, ty), label, fill=(255, 255, 255))
    return np.asarray(img)
