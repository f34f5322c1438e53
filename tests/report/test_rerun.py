"""``finder find --rerun out.rrd``: a Rerun recording of a demo-scene episode, read back with the
SDK's RRD reader: points and a camera per routed frame, candidate boxes labelled by key, the
answer; ``--rerun-spawn`` without a viewer, or a bad path, exits 2 before the run."""

from __future__ import annotations

import sys

import pytest

rr = pytest.importorskip("rerun", reason="rerun-sdk is not installed")
from rerun.chunk import RrdReader  # noqa: E402

from finder.cli import main  # noqa: E402
from finder.errors import ConfigError  # noqa: E402
from finder.find_cli import demo_scene_path  # noqa: E402
from finder.report import rerun_log  # noqa: E402
from finder.state import FinderResult  # noqa: E402

DEMO = str(demo_scene_path())
QUERY = "where is the cutting board next to the jar?"  # found in the demo, with support candidates


def _read(path) -> dict[str, dict[str, list]]:
    """entity path -> component column -> its values, over every chunk of the recording."""
    out: dict[str, dict[str, list]] = {}
    for chunk in RrdReader(path).stream().to_chunks():
        batch = chunk.to_record_batch()
        cols = out.setdefault(chunk.entity_path, {})
        for name in batch.schema.names:
            if ":" in name:
                cols.setdefault(name, []).extend(batch.column(name).to_pylist())
    return out


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    d = tmp_path_factory.mktemp("rerun")
    rrd, trace = d / "episode.rrd", d / "trace.json"
    assert main(["find", "--scene", DEMO, "-q", QUERY, "--rerun", str(rrd), "--trace", str(trace)]) == 0
    return FinderResult.from_json(trace.read_text()), _read(rrd)


def test_the_recording_holds_points_and_a_camera_per_routed_frame(recording):
    result, ents = recording
    routed = {f for s in result.trace for f in s.routed_frames}
    assert ents["/world"]["ViewCoordinates:xyz"]
    for f in routed:
        assert ents[f"/world/points/frame_{f}"]["Points3D:positions"][0], f
        cam = ents[f"/world/cameras/frame_{f}"]
        assert {"Pinhole:image_from_camera", "Transform3D:translation"} <= set(cam)
        assert f"/world/cameras/frame_{f}/image" in ents


def test_candidate_boxes_are_labelled_with_their_keys(recording):
    result, ents = recording
    boxes = ents["/world/candidates"]
    labels = {k for row in boxes["Boxes3D:labels"] for k in row}
    assert labels == {c.key for s in result.trace for c in s.candidates}
    assert len(boxes["Boxes3D:centers"]) == len(result.trace)  # one row of boxes per loop
    answer = ents["/world/answer"]["Boxes3D:labels"][0][0]
    assert result.candidate_key in answer and result.label in answer
    assert "/log/judge" in ents and "/summary" in ents


def test_rerun_spawn_without_a_viewer_exits_2_before_the_run(monkeypatch, capsys):
    from finder.api import Finder

    monkeypatch.setattr(rerun_log, "viewer_binary", lambda: None)
    monkeypatch.setattr(Finder, "find", lambda *a, **k: pytest.fail("the run started"))
    assert main(["find", "--scene", DEMO, "-q", QUERY, "--rerun-spawn"]) == 2
    assert "Rerun viewer" in capsys.readouterr().err


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="DISPLAY/WAYLAND_DISPLAY are Linux's")
def test_rerun_spawn_without_a_display_exits_2_before_the_run(monkeypatch, capsys):
    from finder.api import Finder

    monkeypatch.setattr(rerun_log, "viewer_binary", lambda: "/bin/true")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(Finder, "find", lambda *a, **k: pytest.fail("the run started"))
    assert main(["find", "--scene", DEMO, "-q", QUERY, "--rerun-spawn"]) == 2
    assert "needs a display" in capsys.readouterr().err


def test_a_bad_rerun_path_or_a_missing_sdk_exits_2(monkeypatch, tmp_path, capsys):
    assert main(["find", "--scene", DEMO, "-q", QUERY, "--rerun", str(tmp_path / "no" / "x.rrd")]) == 2
    assert "--rerun file" in capsys.readouterr().err
    monkeypatch.setitem(sys.modules, "rerun", None)
    with pytest.raises(ConfigError, match=r"finder-grounding\[viz\]"):
        rerun_log.require_rerun()
    assert main(["find", "--scene", DEMO, "-q", QUERY, "--rerun", str(tmp_path / "x.rrd")]) == 2
    assert 'pip install "finder-grounding[viz]"' in capsys.readouterr().err
