"""Ray as the benchmarks' engine (finder.engine, finder.ray_engine): a local 2-CPU Ray gives the
same outcomes as a one-process run on the smoke suite (retrieval) and the tiny day suite
(sequential grounding, QA), resumes a torn log, builds the same suite files, runs behind
``finder bench ... --ray``, stops on Ctrl-C with its log whole, and leaves no Ray process
behind. The chunking and the ``--ray`` flag are checked without Ray."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from finder.bench.runner import read_outcomes, run_retrieval
from finder.engine import engine_for, ray_flag_args
from finder.errors import ConfigError
from finder.ray_engine import chunks
from support.signals import interruptible

METHODS = ["static-map", "single-shot", "adaptive+miss_rate=0.2"]
FINDER = str(Path(sys.executable).with_name("finder"))


def _record(o) -> dict:
    """An outcome as compared between engines: everything but wall times."""
    d = o.model_dump(exclude={"time_s"})
    d["extra"] = {k: v for k, v in d["extra"].items() if k != "timings"}
    return d


def _ray_processes() -> set[int]:
    """Pids of this machine's Ray processes (raylet, GCS, Ray workers)."""
    import psutil

    found = set()
    for p in psutil.process_iter():
        try:
            cmd = " ".join(p.cmdline())
        except psutil.Error:
            continue
        if "ray/core/src/ray" in cmd or cmd.startswith("ray::"):
            found.add(p.pid)
    return found


def _none_left(before: set[int]) -> None:
    """Every Ray process started since ``before`` is gone (within 10 s of a shutdown)."""
    deadline = time.monotonic() + 10
    while _ray_processes() - before and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not _ray_processes() - before


# ---------------------------------------------------------------- without Ray
def test_chunks_keep_each_scene_together_and_balance_the_work():
    tasks = [("a", i) for i in range(30)] + [("b", i) for i in range(7)]
    cut = chunks(tasks, lambda t: t[0], cpus=2)
    assert all(len({t[0] for t in c}) == 1 for c in cut)  # no chunk mixes scenes
    assert sorted(t for c in cut for t in c) == sorted(tasks)  # every task once
    assert [len(c) for c in cut] == [3] * 10 + [2, 2, 3]  # about 37 / (8 x 2) each, near-equal per scene
    assert [t[0] for t in cut[0]] == ["a"] * 3 and cut[-1][-1] == ("b", 6)  # scene order kept


def test_ray_flag_takes_an_optional_address():
    assert ray_flag_args(["--ray"]) == ["--ray=local"]
    assert ray_flag_args(["--ray", "-q"]) == ["--ray=local", "-q"]
    assert ray_flag_args(["--ray", "auto", "-q"]) == ["--ray", "auto", "-q"]
    assert ray_flag_args(["--ray=ray://h:10001"]) == ["--ray=ray://h:10001"]


def test_without_the_extra_ray_is_a_clear_error(monkeypatch, demo_suite_folder, tmp_path, capsys):
    from finder.cli import main

    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    with pytest.raises(ConfigError, match=r"pip install 'finder-grounding\[ray\]'"):
        engine_for(2, ray="local")
    args = ["bench", "retrieval", "--suite", str(demo_suite_folder), "--method", "adaptive", "--out", str(tmp_path)]
    assert main([*args, "--ray", "-q"]) == 2
    err = capsys.readouterr().err
    assert "--ray needs Ray" in err and "pip install" in err and "Traceback" not in err
    assert main([*args, "--method", "best", "--ray"]) == 2  # a bad method is refused before Ray is looked for
    assert "unknown method 'best'" in capsys.readouterr().err


def test_workers_above_one_give_a_pool_and_ray_refuses_workers_for_a_cluster(monkeypatch):
    with engine_for(2) as eng:
        assert eng.name == "pool" and eng.slots == 2
        assert sorted(eng.map(abs, [-3, 1, -2])) == [1, 2, 3]
    with engine_for(1) as eng:
        assert eng.name == "serial" and list(eng.map(abs, [-1])) == [1]
    pytest.importorskip("ray")
    with pytest.raises(ConfigError, match="--workers sets the CPUs of a local Ray only"):
        engine_for(2, ray="auto")


# ---------------------------------------------------------------- a local Ray with 2 CPUs
@pytest.fixture(scope="module")
def ray_engine():
    pytest.importorskip("ray")
    from finder.ray_engine import RayEngine

    before = _ray_processes()
    eng = RayEngine("local", cpus=2)
    assert eng.slots == 2 and _ray_processes() - before
    yield eng
    eng.close()
    assert not eng._ray.is_initialized()
    _none_left(before)


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    pytest.importorskip("finder.world.scenes.generate")
    pytest.importorskip("embreex")
    from finder.world.suites import build_suite

    return build_suite("smoke-v1", tmp_path_factory.mktemp("smoke") / "suite", progress=None)


def _digest(root: Path) -> dict[str, str]:
    """Every file of a built suite by content; build.json without its build seconds."""
    out = {}
    for p in sorted(root.rglob("*")):
        if p.is_file() and p.name != "suite.json":
            data = p.read_bytes()
            if p.name == "build.json":
                info = json.loads(data)
                info.pop("seconds", None)
                data = json.dumps(info, sort_keys=True).encode()
            out[str(p.relative_to(root))] = hashlib.sha256(data).hexdigest()
    return out


@pytest.mark.slow
def test_ray_outcomes_and_resume_equal_a_one_process_run(ray_engine, smoke, tmp_path):
    from finder.world.suites import load_suite

    suite = load_suite(smoke)
    local = run_retrieval(suite, METHODS, tmp_path / "local", workers=1)
    out = tmp_path / "ray"
    first = run_retrieval(suite, ["adaptive+miss_rate=0.2"], out, engine=ray_engine, limit=3)
    log = out / "adaptive_miss_rate=0.2.jsonl"
    assert len(first["adaptive+miss_rate=0.2"]) == 6 == len(read_outcomes(log))  # 3 per scene
    with open(log, "a") as fh:  # a query killed mid-write leaves a torn line
        fh.write('{"query_id": "smoke')
    on_ray = run_retrieval(suite, METHODS, out, engine=ray_engine)
    assert len(read_outcomes(log)) == len(suite.queries)  # the 6 logged ones did not run again
    assert log.read_text().endswith("\n")
    for m in METHODS:
        assert len(on_ray[m]) == len(suite.queries) == 40
        assert [_record(o) for o in on_ray[m]] == [_record(o) for o in local[m]], m


def test_a_task_error_reaches_the_driver_as_itself(ray_engine, tmp_path):
    from finder.bench.engine import worker_scene
    from finder.errors import FinderError

    missing = str(tmp_path / "no-scene")
    with pytest.raises(FinderError) as local:  # what the pool and this process raise
        worker_scene(missing)
    with pytest.raises(type(local.value)) as remote:
        list(ray_engine.map(worker_scene, [missing]))
    assert remote.value.message == local.value.message and remote.value.fix == local.value.fix


@pytest.mark.slow
def test_sequential_and_qa_on_ray_equal_a_one_process_run(ray_engine, tmp_path):
    from finder.bench.qa import run_qa
    from finder.bench.sequential import bench_scenes, run_sequential
    from finder.world.suites import build_suite

    root = build_suite("day-smoke-v1", tmp_path / "day", progress=None)
    methods = ["harness", "isolated", "static-map"]
    for run, what in ((run_sequential, "chains"), (run_qa, "questions")):
        label, scenes = bench_scenes(str(root), None, what)
        local = run(label, scenes, methods, tmp_path / f"{what}-local")
        on_ray = run(label, scenes, methods, tmp_path / f"{what}-ray", engine=ray_engine)
        for m in methods:
            assert len(on_ray[m]) == sum(len(s.items) for s in scenes) > 0
            assert [o.model_dump(exclude={"time_s"}) for o in on_ray[m]] == [
                o.model_dump(exclude={"time_s"}) for o in local[m]
            ], (what, m)
        assert (tmp_path / f"{what}-ray" / "maps").is_dir()  # the static maps were built on Ray


@pytest.mark.slow
def test_world_suite_on_ray_builds_the_same_files(ray_engine, smoke, tmp_path):
    from finder.world.suites import build_suite

    root = build_suite("smoke-v1", tmp_path / "suite", engine=ray_engine)
    assert _digest(root) == _digest(smoke)


@pytest.mark.slow
def test_bench_cli_runs_on_ray(ray_engine, smoke, tmp_path, capsys):
    from finder.cli import main

    out = tmp_path / "cli"
    args = ["bench", "retrieval", "--suite", str(smoke), "--method", "adaptive", "--limit", "2", "--out", str(out)]
    assert main([*args, "--ray", "-q"]) == 0  # joins the Ray this process runs (left running)
    assert ray_engine._ray.is_initialized()
    assert "on Ray (local)" in (out / "report.md").read_text()
    assert len(read_outcomes(out / "adaptive.jsonl")) == 4
    capsys.readouterr()
    assert main([*args, "--ray", "-q"]) == 0  # a rerun resumes: nothing left to run
    assert len(read_outcomes(out / "adaptive.jsonl")) == 4


@pytest.mark.slow
def test_ctrl_c_stops_a_ray_run_keeps_its_log_whole_and_it_resumes(smoke, tmp_path):
    pytest.importorskip("ray")
    out = tmp_path / "out"
    log = out / "adaptive.jsonl"
    args = [FINDER, "bench", "retrieval", "--suite", str(smoke), "--method", "adaptive", "--out", str(out)]
    env = {**os.environ, "FINDER_TEXT_SIMILARITY": "lexical"}
    before = _ray_processes()
    p = subprocess.Popen(
        [*args, "--ray", "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        stdin=subprocess.DEVNULL,
        start_new_session=True,
        preexec_fn=interruptible,
    )
    try:
        deadline = time.monotonic() + 120
        while not (log.exists() and log.read_text().count("\n") >= 2) and p.poll() is None:
            assert time.monotonic() < deadline, "no query logged in 120 s"
            time.sleep(0.05)
        assert p.poll() is None, "the benchmark finished before it could be interrupted"
        t0 = time.monotonic()
        os.killpg(p.pid, signal.SIGINT)  # as a terminal's Ctrl-C does: the whole process group
        _, err = p.communicate(timeout=30)
        stopped = time.monotonic() - t0
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    assert p.returncode == 130 and stopped < 5.0, (stopped, err[-1500:])
    assert "Traceback" not in err and "rerun the same command to resume" in err
    _none_left(before)  # its local Ray was shut down
    text = log.read_text()
    logged = read_outcomes(log)
    assert text.endswith("\n") and len(logged) == text.count("\n") < 40
    again = subprocess.run(  # resumed on a process pool: the log is the same whatever the engine
        [*args, "--workers", "2"], capture_output=True, text=True, timeout=300, env=env, stdin=subprocess.DEVNULL
    )
    assert again.returncode == 0, again.stderr[-1500:]
    assert f"{len(logged)} queries already logged" in again.stdout
    final = read_outcomes(log)
    assert len(final) == len({o.query_id for o in final}) == 40  # every query once: nothing rerun
