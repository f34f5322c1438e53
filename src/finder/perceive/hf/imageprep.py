"""Square resize + normalise for SAM3 and SAM2, in torch.

transformers' ``Sam3ImageProcessor`` and ``Sam2ImageProcessor`` exist only as
torchvision-backed processors (no PIL variant), and a torchvision build matching the
CPU torch wheel is not always installable. Both do the same simple thing - resize to
``size`` ignoring the aspect ratio (bilinear, antialiased), rescale, normalise - so
Finder does it here with torch alone, reading the settings the checkpoint saved
(``processor_config.json`` or ``preprocessor_config.json``). Results match the
torchvision processor up to resampling rounding (it resizes uint8, this resizes float).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from finder.perceive.hf.loading import image_processor_config

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


class SquareImagePrep:
    """Settings of a square-resize image processor, read from a model folder."""

    def __init__(self, folder: Path, default_size: int, default_mean=IMAGENET_MEAN, default_std=IMAGENET_STD):
        cfg = image_processor_config(folder)
        size = cfg.get("size") or {}
        self.height = int(size.get("height", size.get("longest_edge", default_size)))
        self.width = int(size.get("width", size.get("longest_edge", default_size)))
        self.mean = tuple(cfg.get("image_mean") or default_mean)
        self.std = tuple(cfg.get("image_std") or default_std)
        self.rescale = float(cfg.get("rescale_factor", 1 / 255)) if cfg.get("do_rescale", True) else 1.0
        self.normalize = bool(cfg.get("do_normalize", True))

    def __call__(self, images: list[np.ndarray], device: str, dtype: Any):
        """(B, 3, height, width) pixel values for RGB uint8 images of any (equal or not) size."""
        import torch
        import torch.nn.functional as F

        out = []
        for img in images:
            t = torch.from_numpy(np.array(img, dtype=np.uint8)).to(device).permute(2, 0, 1)[None].float()
            t = F.interpolate(t, size=(self.height, self.width), mode="bilinear", align_corners=False, antialias=True)
            out.append(t.clamp_(0, 255))
        px = torch.cat(out) * self.rescale
        if self.normalize:
            mean = torch.tensor(self.mean, device=device).view(1, 3, 1, 1)
            std = torch.tensor(self.std, device=device).view(1, 3, 1, 1)
            px = (px - mean) / std
        return px.to(dtype)
