"""Finding and loading Hugging Face weights, offline only.

Finder never downloads at run time: weights come either from a local folder
(``model_path``) or from the Hugging Face cache (``model_id``, looked up with
``local_files_only=True``). Every failure says what was looked for and how to get it.

Nothing here imports torch or transformers at module level, so the registry can
import the backends on a machine without them and report a clear error only when
one is actually chosen.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from typing import Any

from finder.errors import ConfigError

INSTALL_FIX = 'install the detector extras: pip install -e ".[detectors]" (torch and transformers)'


def require_hf(extra: tuple[str, ...] = ()) -> None:
    """Raise ConfigError unless torch and transformers (and ``extra``) can be imported."""
    missing = [m for m in ("torch", "transformers", "huggingface_hub", *extra) if importlib.util.find_spec(m) is None]
    if missing:
        raise ConfigError(f"the Hugging Face detectors need {', '.join(missing)}, which is not installed", INSTALL_FIX)


def download_hint(model_id: str, gated: bool = False) -> str:
    """How a user gets ``model_id`` onto this machine (shown in errors and docs)."""
    licence = (
        f"accept the licence on https://huggingface.co/{model_id}, log in with `hf auth login`, then " if gated else ""
    )
    return (
        f"{licence}run `hf download {model_id} --local-dir DIR` (older huggingface_hub: "
        f"`huggingface-cli download {model_id} --local-dir DIR`) on a machine with internet, "
        f"and pass model_path=DIR (CLI: --model-path DIR)"
    )


def resolve_weights(
    what: str, model_path: str | Path | None, model_id: str | None, default_id: str, gated: bool = False
) -> tuple[Path, str]:
    """The local folder holding ``what``'s weights and a stable reference for cache keys.

    ``model_path`` wins over ``model_id``; without either, ``default_id`` is looked up
    in the Hugging Face cache (``HF_HUB_CACHE`` / ``HF_HOME``).
    """
    if model_path is not None:
        p = Path(model_path).expanduser()
        if not p.is_dir():
            raise ConfigError(
                f"{what} weights not found: {p} is not a folder", download_hint(model_id or default_id, gated)
            )
        if not (p / "config.json").is_file():
            raise ConfigError(
                f"{what} weights not found: {p} has no config.json (not a Hugging Face model folder)",
                download_hint(model_id or default_id, gated),
            )
        return p.resolve(), f"path:{p.resolve()}"
    mid = model_id or default_id
    from huggingface_hub import constants, snapshot_download

    try:
        folder = Path(snapshot_download(mid, local_files_only=True))
    except Exception as e:  # LocalEntryNotFoundError, a bad id, a broken cache: all mean "not here"
        raise ConfigError(
            f"{what} weights {mid!r} are not in the Hugging Face cache ({constants.HF_HUB_CACHE}) "
            f"and Finder never downloads at run time ({type(e).__name__})",
            download_hint(mid, gated),
        ) from e
    if not (folder / "config.json").is_file():
        raise ConfigError(
            f"{what} weights {mid!r}: the cached snapshot {folder} has no config.json", download_hint(mid, gated)
        )
    return folder, f"id:{mid}"


def read_json(folder: Path, name: str) -> dict[str, Any]:
    p = folder / name
    if not p.is_file():
        return {}
    try:
        return json.loads(p.read_text())
    except json.JSONDecodeError as e:
        raise ConfigError(f"{p} is not valid JSON: {e}", "restore the model folder's file from its source") from e


def check_model_type(folder: Path, what: str, expected: tuple[str, ...]) -> str:
    """Refuse a folder holding another architecture before any heavy loading."""
    model_type = read_json(folder, "config.json").get("model_type", "")
    if model_type not in expected:
        raise ConfigError(
            f"{folder} holds a {model_type or 'unknown'!r} model; the {what} backend needs "
            f"{' or '.join(repr(e) for e in expected)}",
            "point model_path at the right weights folder",
        )
    return model_type


def image_processor_config(folder: Path) -> dict[str, Any]:
    """The image-processor settings of a saved processor (either file layout transformers writes)."""
    proc = read_json(folder, "processor_config.json").get("image_processor")
    return proc if isinstance(proc, dict) else read_json(folder, "preprocessor_config.json")


def transformers_class(name: str) -> Any:
    """``transformers.<name>``, or a ConfigError naming the installed version when it lacks it."""
    import transformers

    cls = getattr(transformers, name, None)
    if cls is None:
        raise ConfigError(
            f"transformers {transformers.__version__} has no {name}",
            "install a newer transformers (pip install -U transformers; tested with 5.27)",
        )
    return cls


def load_pretrained(cls_name: str, folder: Path, device: str, dtype: Any) -> Any:
    """``cls.from_pretrained(folder)`` offline, moved to ``device`` and in eval mode."""
    cls = transformers_class(cls_name)
    try:
        model = cls.from_pretrained(str(folder), local_files_only=True, dtype=dtype)
    except (OSError, ValueError, KeyError, RuntimeError) as e:
        raise ConfigError(
            f"could not load {cls_name} from {folder}: {e}", "check that the folder is a complete download of the model"
        ) from e
    return model.to(device).eval()


def load_auto(kind: str, folder: Path) -> Any:
    """AutoProcessor / AutoTokenizer from ``folder`` offline, with a clear error."""
    cls = transformers_class(kind)
    try:
        return cls.from_pretrained(str(folder), local_files_only=True)
    except (OSError, ValueError, KeyError, TypeError, ImportError) as e:
        raise ConfigError(
            f"could not load the {kind[4:].lower()} from {folder}: {e}",
            "the folder must hold the tokenizer/processor files saved with the model",
        ) from e
