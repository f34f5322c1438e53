"""``POST /v1/jobs/{id}/answer`` through the service's HTTP client (issue 31): a job whose query fits two objects
equally (config ask "auto") ends needs_clarification with a question and options; an answer by
number or by words ends it found at the chosen object, and a found answer joins the session;
bad answers get 422 naming the field, a job with no question 409."""

from __future__ import annotations

import math
import shutil
import time

import pytest

pytest.importorskip("fastapi")
pytest.importorskip("httpx")

from fastapi.testclient import TestClient  # noqa: E402

from finder.find_cli import demo_scene_path  # noqa: E402
from finder.scene import load_scene  # noqa: E402
from finder.service.app import create_app  # noqa: E402
from finder.service.models import ServiceSettings  # noqa: E402

PILLOW = {"scene": "demo", "query": "the pillow", "config": {"ask": "auto"}}
UNTIL = ("found", "not_found", "error", "cancelled", "needs_clarification")


class Srv:
    def __init__(self, client: TestClient):
        self.client = client

    def find(self, body: dict) -> str:
        r = self.client.post("/v1/find", json=body)
        assert r.status_code == 202, r.text
        return r.json()["id"]

    def wait(self, job_id: str, until=UNTIL, timeout: float = 60) -> dict:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            view = self.client.get(f"/v1/jobs/{job_id}").json()
            if view["status"] in until:
                return view
            time.sleep(0.02)
        raise AssertionError(f"job {job_id} still {view['status']} after {timeout} s")


def err(r, status: int, field: str | None = "?") -> dict:
    assert r.status_code == status, (r.status_code, r.text)
    e = r.json()["error"]
    assert e["message"] and e["fix"], e  # every error says what is wrong and what to do
    if field != "?":
        assert e["field"] == field, e
    return e


@pytest.fixture(scope="module")
def srv(tmp_path_factory):
    root = tmp_path_factory.mktemp("answer")
    shutil.copytree(demo_scene_path(), root / "demo")
    with TestClient(create_app(ServiceSettings(data_root=root))) as client:
        yield Srv(client)


def _asked(srv, **extra) -> dict:
    view = srv.wait(srv.find({**PILLOW, **extra}))
    assert view["status"] == "needs_clarification", view
    return view


def test_a_tie_asks_and_an_answer_by_number_finds_the_chosen_object(srv):
    view = _asked(srv)
    res = view["result"]
    assert res["question"].startswith("Do you mean") and len(res["options"]) == 2
    second = res["options"][1]
    r = srv.client.post(f"/v1/jobs/{view['id']}/answer", json={"option": 2})
    assert r.status_code == 200, r.text
    done = r.json()
    assert done["status"] == "found" and done["result"]["candidate_key"] == second["candidate_key"]
    assert srv.client.get(f"/v1/jobs/{view['id']}").json()["status"] == "found"
    err(srv.client.post(f"/v1/jobs/{view['id']}/answer", json={"option": 1}), 409, "job_id")  # answered


def test_an_answer_in_words_is_read_against_the_options(srv):
    view = _asked(srv)
    scene = load_scene(demo_scene_path())
    for opt in view["result"]["options"]:
        truth = min(scene.objects, key=lambda o: math.dist(o.centroid, opt["position"]))
        room = truth.room.replace("_", " ")
        r = srv.client.post(f"/v1/jobs/{view['id']}/answer", json={"text": f"the one in the {room}"})
        assert r.status_code == 200, r.text
        assert r.json()["result"]["candidate_key"] == opt["candidate_key"]
        # the job is found now; ask again for the other option
        view = _asked(srv)


def test_bad_answers_name_the_field(srv):
    view = _asked(srv)
    url = f"/v1/jobs/{view['id']}/answer"
    err(srv.client.post(url, json={"option": 3}), 422, "option")
    err(srv.client.post(url, json={"text": "the pillow"}), 422, "text")  # true of both
    err(srv.client.post(url, json={}), 422)
    err(srv.client.post(url, json={"option": 1, "text": "the first"}), 422)
    err(srv.client.post("/v1/jobs/nope/answer", json={"option": 1}), 404, "job_id")
    plain = srv.wait(srv.find({"scene": "demo", "query": "the pillow"}))
    assert plain["status"] == "found"  # ask "never" (the default): today's answer
    err(srv.client.post(f"/v1/jobs/{plain['id']}/answer", json={"option": 1}), 409, "job_id")


def test_the_chosen_object_joins_the_session(srv):
    sid = srv.client.post("/v1/sessions").json()["id"]
    view = _asked(srv, session_id=sid)
    assert srv.client.get(f"/v1/sessions/{sid}").json()["history"] == []  # a question is no answer
    r = srv.client.post(f"/v1/jobs/{view['id']}/answer", json={"option": 1})
    assert r.status_code == 200, r.text
    hist = srv.client.get(f"/v1/sessions/{sid}").json()["history"]
    assert [h["candidate_key"] for h in hist] == [view["result"]["options"][0]["candidate_key"]]
