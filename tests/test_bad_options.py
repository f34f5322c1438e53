"""Bad options and config files: each a clear `error:` + `fix:` on stderr and exit 2, no traceback."""

from __future__ import annotations

import json

import pytest

from finder.cli import main
from finder.config import FinderConfig
from finder.find_cli import demo_scene_path

DEMO = str(demo_scene_path())


def config_file(tmp_path, content) -> str:
    p = tmp_path / "cfg.json"
    p.write_text(content if isinstance(content, str) else json.dumps(content))
    return str(p)


@pytest.mark.parametrize(
    "make_args, says",
    [
        (lambda t: ["--max-loops", "1000000"], "max_loops: Input should be less than or equal to 20"),
        (lambda t: ["--max-loops", "0"], "max_loops: Input should be greater than or equal to 1"),
        (lambda t: ["--config", config_file(t, [1, 2])], "holds a JSON list, not an object"),
        (lambda t: ["--config", config_file(t, "{not json")], "is not valid JSON"),
        (lambda t: ["--config", str(t)], "is a folder"),
        (lambda t: ["--config", config_file(t, {"frame_cap": 10**9})], "frame_cap: Input should be less than"),
        (lambda t: ["--config", config_file(t, {"no_such_field": 1})], "no_such_field: Extra inputs"),
        (lambda t: ["--query", ""], "the query is empty"),
    ],
)
def test_bad_options_exit_2_with_a_message(tmp_path, capsys, make_args, says):
    args = ["find", "--scene", DEMO, "--query", "the towel in the bathroom", *make_args(tmp_path)]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert says in err and "fix:" in err and "Traceback" not in err


def test_every_budget_has_an_upper_bound():
    unbounded = [
        name
        for name, f in FinderConfig.model_fields.items()
        if name != "seed"
        and f.annotation in (int, float)
        and not any(hasattr(m, "le") or hasattr(m, "lt") for m in f.metadata)
    ]
    assert unbounded == []
