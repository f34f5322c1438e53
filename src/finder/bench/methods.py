"""Method strings of the benchmarks: a preset or a baseline, plus detector options.

    adaptive                      Finder with the default preset
    single-shot                   any preset name of finder.config.PRESETS
    static-map                    the one-shot static-map baseline (ConceptGraphs / HOV-SG style)
    adaptive+miss_rate=0.3        detector options after '+', comma-separated key=value
    static-map+miss_rate=0.3,false_positive_rate=0.1
    adaptive@frame_cap=50,primary_phrases=1   FinderConfig overrides after '@' (budget sweeps)
    adaptive@frame_cap=50+miss_rate=0.3       both

Every method under one benchmark runs with identical perception: the same detector and
options, unless a method string overrides them. :meth:`MethodSpec.check` builds a method's
stages once, so a bad name or option is refused before a benchmark runs any query.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

from pydantic import ValidationError

from finder.config import PRESETS, FinderConfig, preset
from finder.errors import ConfigError

BASELINES = ("static-map",)
_OPTIONS_FIX = "check the method's +key=value detector options and @key=value overrides"


@dataclass(frozen=True)
class MethodSpec:
    name: str  # the method string as given
    kind: str  # "finder" | "static-map"
    base: str  # preset or baseline name
    detector_options: dict[str, Any] = field(default_factory=dict)
    config_overrides: dict[str, Any] = field(default_factory=dict)  # FinderConfig fields after '@'

    def config(self, perception: dict[str, Any] | None = None, **overrides: Any) -> FinderConfig:
        """FinderConfig of this method; ``perception`` is the shared detector options."""
        opts = {**(perception or {}), **self.detector_options}
        base = "adaptive" if self.kind != "finder" else self.base
        cfg = preset(base, **{**self.config_overrides, **overrides})
        return cfg.with_(detector=cfg.detector.with_(**opts))

    def check(self, perception: dict[str, Any] | None = None) -> FinderConfig:
        """The config of :meth:`config`, its stages built once: a ConfigError names a bad option."""
        from finder.loop import Stages

        try:
            cfg = self.config(perception)  # FinderConfig checks the options against the stages' Options
        except ConfigError as e:
            raise ConfigError(f"method {self.name!r}: {e.message}", e.fix or _OPTIONS_FIX) from e
        except ValidationError as e:
            first = e.errors()[0]
            where = ".".join(map(str, first["loc"])) or "config"
            raise ConfigError(f"method {self.name!r}: {where}: {first['msg']}", _OPTIONS_FIX) from None
        noise = cfg.detector.options().get("score_noise", 0.0)  # the annotation detector checks its rates only
        if isinstance(noise, bool) or not isinstance(noise, (int, float)) or not math.isfinite(noise) or noise < 0:
            raise ConfigError(
                f"method {self.name!r}: score_noise must be a number >= 0, got {noise!r}",
                "e.g. +score_noise=0.1",
            )
        try:
            Stages.from_config(cfg)
        except ConfigError as e:
            raise ConfigError(f"method {self.name!r}: {e.message}", e.fix or _OPTIONS_FIX) from e
        return cfg


def _value(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def _pairs(text: str, items: str, sign: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for item in filter(None, items.split(",")):
        k, eq, v = item.partition("=")
        if not eq or not k.strip():
            raise ConfigError(
                f"method {text!r}: option {item!r} is not key=value",
                f"write options as {sign}key=value, comma-separated, e.g. {_EXAMPLE[sign]}",
            )
        out[k.strip()] = _value(v.strip())
    return out


_EXAMPLE = {"+": "adaptive+miss_rate=0.3", "@": "adaptive@frame_cap=50,primary_phrases=1"}
_METHODS_FIX = "methods: {}, optionally @key=value config overrides and +key=value detector options"


def _check_overrides(text: str, base: str, over: dict[str, Any]) -> None:
    """The '@' overrides of ``text`` validated as FinderConfig fields of preset ``base``: a bad value
    is a ConfigError naming the field and the bound, as a bad ``+`` detector option is."""
    bad = [k for k in over if k not in FinderConfig.model_fields]
    if bad:
        raise ConfigError(
            f"method {text!r}: {', '.join(bad)} not FinderConfig field(s)",
            "e.g. @frame_cap=50; the fields are those of FinderConfig (finder/config.py)",
        )
    try:
        preset(base, **over)
    except ValidationError as e:
        what = "; ".join(
            f"{'.'.join(map(str, x['loc'])) or 'config'}: {x['msg']} (got {x.get('input')!r:.60})" for x in e.errors()
        )
        raise ConfigError(
            f"method {text!r}: {what}", "give each @key=value a value FinderConfig accepts, e.g. @frame_cap=50"
        ) from None
    except ConfigError as e:
        raise ConfigError(f"method {text!r}: {e.message}", e.fix or "see FinderConfig in finder/config.py") from None


def parse_method(text: str) -> MethodSpec:
    """The :class:`MethodSpec` of a method string; ConfigError (with a fix) for an unknown base,
    an option that is not key=value, or an '@' override FinderConfig refuses."""
    base, _, opts = text.strip().partition("+")
    base, _, cfg_opts = base.partition("@")
    if base in BASELINES:
        kind = base
    elif base in PRESETS:
        kind = "finder"
    else:
        raise ConfigError(f"unknown method {base!r}", _METHODS_FIX.format(", ".join([*BASELINES, *PRESETS])))
    det = _pairs(text, opts, "+")
    over = _pairs(text, cfg_opts, "@")
    if over and kind != "finder":
        raise ConfigError(
            f"method {text!r}: '@' config overrides apply to Finder presets only",
            f"drop the '@' part, or use a preset: {', '.join(PRESETS)}",
        )
    if over:
        _check_overrides(text, base, over)
    return MethodSpec(name=text.strip(), kind=kind, base=base, detector_options=det, config_overrides=over)
