"""finder.limits: each input limit is one rule, refused with a message naming it."""

from __future__ import annotations

import json

import pytest

from finder import limits
from finder.errors import ConfigError, OutputError, write_after_work


def test_query_limits_name_the_limit():
    limits.check_query("the towel in the bathroom")  # a normal query passes
    limits.check_query("x" * limits.MAX_WORD_CHARS)
    with pytest.raises(ConfigError, match="MAX_QUERY_CHARS") as e:
        limits.check_query("the towel " * 1000)
    assert e.value.fix
    with pytest.raises(ConfigError, match="MAX_WORD_CHARS"):
        limits.check_query("the " + "x" * (limits.MAX_WORD_CHARS + 1))


@pytest.mark.parametrize(
    "text,depth",
    [("{}", 1), ('{"a": [1, [2]]}', 3), ('{"a": "[[[[[[ in a string ]"}', 1), ('"\\"[["', 0), ("", 0)],
)
def test_json_depth_skips_strings(text, depth):
    assert limits.json_depth(text) == depth


def test_loads_json_refuses_deep_nesting_before_parsing():
    deep = "[" * 100_000 + "]" * 100_000
    with pytest.raises(ConfigError, match="MAX_JSON_DEPTH") as e:
        limits.loads_json(deep, "scene.json", "write a flat JSON object")
    assert e.value.fix == "write a flat JSON object"
    ok = "[" * limits.MAX_JSON_DEPTH + "]" * limits.MAX_JSON_DEPTH
    assert isinstance(limits.loads_json(ok, "x", "y"), list)
    assert limits.loads_json(json.dumps({"a": 1}), "x", "y") == {"a": 1}
    with pytest.raises(ConfigError, match="not valid JSON"):
        limits.loads_json("{", "x", "y")


@pytest.mark.parametrize("value", [0, -1])
def test_check_limit_is_at_least_one(value):
    limits.check_limit(None)
    limits.check_limit(1)
    with pytest.raises(ConfigError, match=f"--keep must be at least 1 \\(got {value}\\)"):
        limits.check_limit(value, "--keep")


def test_write_after_work_is_atomic_and_names_the_path(tmp_path, monkeypatch):
    out = tmp_path / "trace.json"
    out.write_text("old")
    write_after_work(out, "new", "--trace file")
    assert out.read_text() == "new"
    assert [p.name for p in tmp_path.iterdir()] == ["trace.json"]  # no temporary file left

    def full(*a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("os.replace", full)
    with pytest.raises(OutputError, match=str(out)) as e:
        write_after_work(out, "newer", "--trace file")
    assert "No space left" in e.value.message and e.value.fix
    assert out.read_text() == "new"  # the old file is intact, no half write
    assert [p.name for p in tmp_path.iterdir()] == ["trace.json"]
