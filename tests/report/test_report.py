"""The HTML report of an episode (``finder find --report``, ``finder report``): one self-contained
file, one section per loop, images as data URLs, nothing fetched from the network; bad output
paths refused before the run; and a real headless Chromium loads it without errors."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from html import unescape
from html.parser import HTMLParser
from pathlib import Path

import pytest

from finder.cli import main
from finder.errors import ConfigError
from finder.find_cli import demo_scene_path
from finder.models.images import decode_data_url
from finder.report import render_report, require_jinja2, truth_from_queries

DEMO = str(demo_scene_path())
QUERY = "find the white bedside table close to the rug"  # a multi-loop episode of the demo scene
REPO = Path(__file__).resolve().parents[2]


class _Collect(HTMLParser):
    def __init__(self):
        super().__init__()
        self.loops, self.imgs, self.tags = [], [], set()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.add(tag)
        if tag == "section" and "loop" in (a.get("class") or "").split():
            self.loops.append(a["id"])
        if tag == "img":
            self.imgs.append(a["src"])


def _parse(html: str) -> _Collect:
    p = _Collect()
    p.feed(html)
    return p


@pytest.fixture(scope="module")
def episode():
    from finder.api import Finder
    from finder.config import preset
    from finder.scene import load_scene
    from finder.state import FinderRequest

    scene = load_scene(DEMO)
    result = Finder(preset("adaptive")).find(scene, FinderRequest(query=QUERY))
    assert 1 <= len(result.trace) <= 3
    return scene, result


@pytest.fixture(scope="module")
def report_html(episode):
    scene, result = episode
    return render_report(result, scene, truth_from_queries(scene, QUERY))


def test_report_has_a_section_per_loop_and_only_embedded_images(episode, report_html):
    _, result = episode
    page = _parse(report_html)
    assert page.loops == [f"loop-{s.loop_index + 1}" for s in result.trace]
    assert page.imgs and all(src.startswith("data:image/jpeg;base64,") for src in page.imgs)
    assert decode_data_url(page.imgs[0]).shape[1] == 160  # small thumbnails
    assert "http://" not in report_html and "https://" not in report_html
    assert not {"script", "link", "iframe"} & page.tags  # no external JS/CSS, nothing to fetch
    assert len(report_html.encode()) < 3 * 2**20
    text = unescape(report_html)
    for snap in result.trace:  # plan, candidates, evidence, verifier and judge of every loop
        assert snap.plan.primary.name in text and snap.decision.reason in text
        assert all(c.key in text for c in snap.candidates)
        assert all(v.rationale in text for v in snap.selection.verifications)
    assert report_html.count("<svg") == len(result.trace)  # a map per loop
    assert "ground truth" in text and result.query in text


def test_report_without_scene_renders_what_the_trace_has(episode):
    _, result = episode
    html = render_report(result)
    page = _parse(html)
    assert len(page.loops) == len(result.trace) and not page.imgs
    assert html.count("<svg") == len(result.trace)  # the candidates' boxes alone
    assert "scene</th><td>not given" in html


def test_report_escapes_what_the_stages_wrote(episode):
    _, result = episode
    html = render_report(result.model_copy(update={"query": "<script>alert(1)</script>"}))
    assert "<script>" not in html and "&lt;script&gt;alert(1)&lt;/script&gt;" in html


def _timing_rows(html: str) -> list[list[list[str]]]:
    """Each timings table of the page as rows of (class, stage, part, seconds, share)."""
    import re

    tables = re.findall(r'<table class="grid timings">(.*?)</table>', html, re.S)
    row = re.compile(r'<tr class="(\w+)"><td>(.*?)</td><td>(.*?)</td><td>(.*?)</td><td>(.*?)</td></tr>')
    return [[list(m) for m in row.findall(t)] for t in tables]


def test_report_nests_each_stages_parts_under_it(episode):
    _, result = episode
    loop_t = {"plan": 0.5, "plan.model": 0.25, "detect": 2.0, "detect.forward": 1.5, "detect.pre": 0.25}
    trace = [s.model_copy(update={"timings": loop_t}) for s in result.trace[:1]]
    timings = {**loop_t, "total": 4.0}
    html = render_report(result.model_copy(update={"trace": trace, "timings": timings}))
    summary, loop = _timing_rows(html)
    assert summary == [
        ["stage", "plan", "", "0.500", "12.5%"],
        ["part", "", "model", "0.250", "6.2%"],
        ["part", "", "other", "0.250", "6.2%"],
        ["stage", "detect", "", "2.000", "50.0%"],
        ["part", "", "forward", "1.500", "37.5%"],
        ["part", "", "pre", "0.250", "6.2%"],
        ["part", "", "other", "0.250", "6.2%"],
        ["stage", "model calls", "", "0.250", "6.2%"],
        ["stage", "outside stages", "", "1.500", "37.5%"],
        ["total", "total", "", "4.000", "100.0%"],
    ]
    assert [r[1] or r[2] for r in loop][:2] == ["plan", "model"] and loop[3][4] == "80.0%"  # of the loop's 2.5 s
    # the episode's own timings, stage by stage, every loop
    page = render_report(result)
    tables = _timing_rows(page)
    assert len(tables) == 1 + len(result.trace)
    assert [r[1] for r in tables[0] if r[0] == "stage"][:2] == ["plan", "route"] and tables[0][-1][1] == "total"


def test_truth_comes_from_the_scenes_queries_file(episode):
    scene, _ = episode
    assert truth_from_queries(scene, "  Find the white   bedside table close to the rug ") == 3
    assert truth_from_queries(scene, "something never asked") is None


def test_importing_the_package_imports_no_jinja2_matplotlib_or_rerun():
    code = (
        "import sys, finder.report, finder.report.cli; "
        "print(sorted(m for m in ('jinja2', 'matplotlib', 'rerun') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_missing_jinja2_is_a_config_error_naming_the_extra(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "jinja2", None)  # import jinja2 now fails
    with pytest.raises(ConfigError, match=r"finder-grounding\[report\]"):
        require_jinja2()
    assert main(["find", "--scene", DEMO, "-q", QUERY, "--report", str(tmp_path / "r.html")]) == 2
    assert 'pip install "finder-grounding[report]"' in capsys.readouterr().err


def test_find_report_and_report_of_a_saved_trace(tmp_path, capsys):
    out, trace = tmp_path / "find.html", tmp_path / "trace.json"
    assert main(["find", "--scene", DEMO, "-q", QUERY, "--report", str(out), "--trace", str(trace)]) in (0, 1)
    assert "report:" in capsys.readouterr().out
    assert _parse(out.read_text()).loops and _parse(out.read_text()).imgs
    again = tmp_path / "again.html"
    assert main(["report", str(trace), "-o", str(again), "--scene", DEMO]) == 0
    assert len(_parse(again.read_text()).imgs) == len(_parse(out.read_text()).imgs)
    bare = tmp_path / "bare.html"
    assert main(["report", str(trace), "-o", str(bare)]) == 0
    assert _parse(bare.read_text()).loops and not _parse(bare.read_text()).imgs


@pytest.mark.parametrize("bad", ["missing/r.html", "."])
def test_a_bad_report_path_is_refused_before_the_run(monkeypatch, tmp_path, capsys, bad):
    from finder.api import Finder

    monkeypatch.setattr(Finder, "find", lambda *a, **k: pytest.fail("the run started"))
    assert main(["find", "--scene", DEMO, "-q", QUERY, "--report", str(tmp_path / bad)]) == 2
    err = capsys.readouterr().err
    assert "--report file" in err and "Traceback" not in err


def test_report_of_a_bad_trace_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    assert main(["report", str(bad), "-o", str(tmp_path / "r.html")]) == 2
    assert main(["report", str(tmp_path / "none.json"), "-o", str(tmp_path / "r.html")]) == 2
    err = capsys.readouterr().err
    assert "is not a FinderResult" in err and "not found" in err


def _chromium() -> str | None:
    return next((p for p in ("/usr/bin/chromium", shutil.which("chromium")) if p and Path(p).exists()), None)


def test_a_real_browser_loads_the_report(report_html, tmp_path):
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    exe = _chromium()
    if exe is None:
        pytest.skip("no Chromium at /usr/bin/chromium or on PATH")
    page_file = tmp_path / "report.html"
    page_file.write_text(report_html, encoding="utf-8")
    shot = tmp_path / "report-screenshot.png"
    errors: list[str] = []
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(
            executable_path=exe,
            args=[
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
            ],
        )
        try:
            page = browser.new_page(viewport={"width": 1200, "height": 900})
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(page_file.as_uri(), wait_until="load")
            widths = page.eval_on_selector_all("img", "imgs => imgs.map(i => i.complete ? i.naturalWidth : 0)")
            sections = page.eval_on_selector_all("section.loop", "s => s.length")
            page.screenshot(path=str(shot), full_page=True)
        finally:
            browser.close()
    assert widths and all(w > 0 for w in widths), widths
    assert sections >= 1 and errors == []
    assert shot.stat().st_size > 10_000
    if os.environ.get("FINDER_TEST_ARTIFACTS"):
        (REPO / "artifacts").mkdir(exist_ok=True)
        shutil.copy(shot, REPO / "artifacts" / "report-screenshot.png")
