"""finder.models.llama_build: the llama.cpp build is verified in a child process and replaced
when it is wrong. Fake interpreters play the bad builds seen here (a native AMX build, a crash
in decode, a wrong version); the real installed build is probed too."""

from __future__ import annotations

import json
import stat
from pathlib import Path

import pytest

from finder.models import llama_build as lb

REAL_VERIFY = lb.verify
PORTABLE = "CPU : SSE3 = 1 | SSSE3 = 1 | AVX = 1 | AVX2 = 1 | F16C = 1 | FMA = 1 | OPENMP = 1 |"
NATIVE = "CPU : SSE3 = 1 | AVX = 1 | AVX2 = 1 | AVX512 = 1 | AVX512_VNNI = 1 | AVX512_BF16 = 1 | AMX_INT8 = 1 |"


def fake_python(tmp_path: Path, lines: list[dict], then: str = "exit 0") -> str:
    """An executable that prints probe lines as the real probe would, then exits or crashes."""
    p = tmp_path / "python"
    body = "".join(f"echo 'FINDER_PROBE {json.dumps(d)}'\n" for d in lines)
    p.write_text(f"#!/bin/sh\n{body}{then}\n")
    p.chmod(p.stat().st_mode | stat.S_IEXEC)
    return str(p)


def done(info: str, version: str = lb.LLAMA_VERSION) -> dict:
    return {"stage": "done", "version": version, "system_info": info, "generated": " table"}


def test_a_portable_build_that_generates_passes(tmp_path):
    pr = lb.verify(fake_python(tmp_path, [done(PORTABLE)]), model_path="m.gguf", flags=lb.DEFAULT_CMAKE_ARGS)
    assert pr.ok and pr.generated == " table" and "AVX2 = 1" in pr.system_info


def test_a_native_build_is_refused_with_the_default_flags_but_not_with_the_users_own(tmp_path):
    py = fake_python(tmp_path, [done(NATIVE)])
    pr = lb.verify(py, model_path="m.gguf", flags=lb.DEFAULT_CMAKE_ARGS)
    assert not pr.ok and "not a portable build" in pr.problems[0] and "AMX_INT8" in pr.problems[0]
    assert lb.verify(py, model_path="m.gguf", flags="-DGGML_NATIVE=ON").ok  # the user asked for native


def test_a_crash_in_decode_is_a_problem_naming_the_signal_and_stage(tmp_path):
    py = fake_python(
        tmp_path,
        [
            {"stage": "load", "version": lb.LLAMA_VERSION, "system_info": PORTABLE},
            {"stage": "decode", "version": lb.LLAMA_VERSION, "system_info": PORTABLE},
        ],
        then="kill -SEGV $$",
    )
    pr = lb.verify(py, model_path="m.gguf", flags=lb.DEFAULT_CMAKE_ARGS)
    assert not pr.ok and pr.returncode < 0
    assert pr.problems == ["the probe was killed by SIGSEGV at stage 'decode'"]


def test_a_wrong_version_or_a_missing_module_is_a_problem(tmp_path):
    pr = lb.verify(fake_python(tmp_path, [done(PORTABLE, "0.3.2")]), model_path="", flags=lb.DEFAULT_CMAKE_ARGS)
    assert any("version 0.3.2 is installed" in p for p in pr.problems)
    (tmp_path / "b").mkdir()
    missing = fake_python(tmp_path / "b", [{"stage": "import", "error": "ModuleNotFoundError: no llama_cpp"}])
    pr = lb.verify(missing, model_path="", flags=lb.DEFAULT_CMAKE_ARGS)
    assert pr.problems == ["llama_cpp does not import: ModuleNotFoundError: no llama_cpp"]


def test_wheels_are_kept_per_version_flags_and_interpreter(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    a, b = lb.wheel_dir("-DGGML_NATIVE=OFF"), lb.wheel_dir("-DGGML_CUDA=on")
    assert a != b and a.parent == tmp_path / "finder" / "wheels" and lb.LLAMA_VERSION in a.name


def test_ensure_replaces_a_bad_kept_wheel_by_a_fresh_build(monkeypatch, tmp_path, capsys):
    """A kept wheel that turns out bad is deleted and rebuilt once from source; then verified."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv("FINDER_LLAMA_CMAKE_ARGS", raising=False)
    monkeypatch.delenv("FINDER_LLAMA_BUILD", raising=False)
    kept = lb.wheel_dir() / "llama_cpp_python-0.3.38-py3-none-linux_x86_64.whl"
    kept.parent.mkdir(parents=True)
    kept.write_text("stale")
    events, probes = [], iter([done(NATIVE), done(NATIVE), done(PORTABLE)])

    def fake_verify(python, model_path=None, flags=None, timeout=0):
        d = next(probes)
        return REAL_VERIFY(fake_python(tmp_path, [d]), model_path="m", flags=flags)

    def fake_build(python, flags, say):
        events.append(("build", flags))
        w = lb.wheel_dir(flags)
        w.mkdir(parents=True, exist_ok=True)
        (w / "llama_cpp_python-0.3.38-py3-none-linux_x86_64.whl").write_text("fresh")
        return w / "llama_cpp_python-0.3.38-py3-none-linux_x86_64.whl"

    monkeypatch.setattr(lb, "verify", fake_verify)
    monkeypatch.setattr(lb, "build_wheel", fake_build)
    monkeypatch.setattr(lb, "install_wheel", lambda py, w, c: events.append(("install", w.read_text())))
    assert lb.ensure(constraint=None, say=lambda s: events.append(("say", s))) == 0
    assert [e for e in events if e[0] != "say"] == [
        ("install", "stale"),
        ("build", lb.DEFAULT_CMAKE_ARGS),
        ("install", "fresh"),
    ]
    assert any("not a portable build" in e[1] for e in events if e[0] == "say")


def test_ensure_refuses_with_a_fix_when_no_build_works(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv("FINDER_LLAMA_BUILD", raising=False)
    monkeypatch.setattr(
        lb,
        "verify",
        lambda *a, **k: REAL_VERIFY(fake_python(tmp_path, [done(NATIVE)]), model_path="m", flags=lb.DEFAULT_CMAKE_ARGS),
    )

    def no_compiler(python, flags, say):
        raise RuntimeError("`pip wheel ...` exited with 1")

    monkeypatch.setattr(lb, "build_wheel", no_compiler)
    assert lb.ensure(say=lambda s: None) == 1
    err = capsys.readouterr().err
    assert err.startswith("error: no working llama-cpp-python") and "fix:" in err and "CMAKE_ARGS=" in err


def test_the_installed_build_verifies():
    """The build `make test` installed: portable kernels and one generated token, in a child."""
    pytest.importorskip("llama_cpp", reason="llama-cpp-python is not installed (extra 'local-llm')")
    pr = lb.verify()
    assert pr.ok, pr.problems
    assert pr.version == lb.LLAMA_VERSION and "AVX" in pr.system_info


def test_pyproject_pins_the_verified_version():
    root = Path(__file__).resolve().parents[2]
    assert f'llama-cpp-python[server]=={lb.LLAMA_VERSION}"' in (root / "pyproject.toml").read_text()
    assert f"llama-cpp-python=={lb.LLAMA_VERSION}\n" in (root / "constraints.txt").read_text()
