"""Device and precision choice for the Hugging Face backends (torch imported on call only)."""

from __future__ import annotations

from typing import Any

from finder.errors import ConfigError

DEVICES = ("auto", "cpu", "cuda", "mps")
DTYPES = ("auto", "float32", "float16", "bfloat16")


def resolve_device(choice: str = "auto") -> str:
    """``"auto"`` picks cuda, then mps, then cpu; ``"cuda:1"`` style indices are kept."""
    import torch

    base = choice.split(":", 1)[0]
    if base not in DEVICES:
        raise ConfigError(f"unknown device {choice!r}", f"use one of {', '.join(DEVICES)} (or cuda:N)")
    mps = getattr(torch.backends, "mps", None)
    has_mps = bool(mps is not None and mps.is_available())
    if base == "auto":
        return "cuda" if torch.cuda.is_available() else "mps" if has_mps else "cpu"
    if base == "cuda" and not torch.cuda.is_available():
        raise ConfigError(
            f"device {choice!r} asked for, but torch {torch.__version__} sees no CUDA GPU",
            'use device="auto" or "cpu", or install a CUDA build of torch',
        )
    if base == "mps" and not has_mps:
        raise ConfigError("device 'mps' asked for, but this torch has no MPS backend", 'use device="auto" or "cpu"')
    return choice


def resolve_dtype(choice: str, device: str) -> Any:
    """``"auto"``: bfloat16 on a GPU that supports it (float16 otherwise, and on mps), float32 on cpu.

    Half precision roughly halves memory and latency on GPUs; on CPUs it is slower
    than float32, which is why ``auto`` keeps float32 there.
    """
    import torch

    if choice not in DTYPES:
        raise ConfigError(f"unknown dtype {choice!r}", f"use one of {', '.join(DTYPES)}")
    if choice == "auto":
        if device.startswith("cuda"):
            return torch.bfloat16 if torch.cuda.is_bf16_supported() else torch.float16
        return torch.float16 if device.startswith("mps") else torch.float32
    return getattr(torch, choice)
