"""The Motion Lab service over a real loopback WebSocket: it survives bad clients, keeps its
token, streams to several clients, and its score is `muybridge simulate`'s."""

from __future__ import annotations

import asyncio
import json
import os
import random
import shlex
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from muybridge.cli import main as cli_main
from muybridge.lab import protocol
from muybridge.lab.live import LivePhysics
from muybridge.lab.server import LabServer

VECTORS = Path(__file__).with_name("lab-messages.json")
# the physics-optimised trot at Fr 0.75: a score with components to compare, where the seed
# trot falls (the worst score, nothing to compare)
TROT = Path(__file__).parents[2] / "data/optimised/trot-fr075.gait"


class Running:
    """A LabServer on its own event loop thread."""

    def __init__(self, save_dir: Path) -> None:
        self.server = LabServer(LivePhysics(TROT, froude=0.75), save_dir,
                                token="test-token-123")
        self.ready = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()
        assert self.ready.wait(30), "the server did not start"

    def _run(self) -> None:
        async def main() -> None:
            self.loop = asyncio.get_running_loop()
            await self.server.serve(lambda s: self.ready.set())
        asyncio.run(main())

    def stop(self) -> None:
        self.loop.call_soon_threadsafe(self.server.stop)
        self.thread.join(10)

    def call(self, fn):  # type: ignore[no-untyped-def]
        """fn() on the server's loop thread, between two physics steps (MuJoCo's model and
        data must not change under a running mj_step: calling in from the test thread
        crashed it)."""
        async def run():  # type: ignore[no-untyped-def]
            return fn()
        return asyncio.run_coroutine_threadsafe(run(), self.loop).result(30)


@pytest.fixture(scope="module")
def running(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Running]:
    r = Running(tmp_path_factory.mktemp("lab-saves"))
    yield r
    r.stop()


@contextmanager
def hello(running: Running, token: str = "test-token-123"):  # type: ignore[no-untyped-def]
    with connect(running.server.url, max_size=None, open_timeout=10) as ws:
        ws.send(json.dumps({"v": 1, "type": "hello", "token": token}))
        yield ws


def receive(ws, kind: str, timeout: float = 10.0) -> dict:  # type: ignore[no-untyped-def]
    """The next message of `kind` (frames and state broadcasts in between are skipped)."""
    end = time.monotonic() + timeout
    while True:
        m = json.loads(ws.recv(timeout=max(0.01, end - time.monotonic())))
        protocol.check(m, "server")
        if m["type"] == kind:
            return m


def test_protocol_vectors() -> None:
    vectors = json.loads(VECTORS.read_text())
    for m in vectors["accept"]:
        protocol.check(m)
    for case in vectors["reject"]:
        with pytest.raises(protocol.ProtocolError):
            protocol.check(case["message"])
        with pytest.raises(protocol.ProtocolError):
            protocol.parse(json.dumps(case["message"]))


def test_listens_on_loopback_only(running: Running) -> None:
    assert running.server.url.startswith("ws://127.0.0.1:")
    addresses = set()
    try:
        for info in socket.getaddrinfo(socket.gethostname(), None, socket.AF_INET):
            addresses.add(info[4][0])
    except OSError:
        pass
    for address in addresses - {"127.0.0.1"}:
        if address.startswith("127."):
            continue
        with pytest.raises(OSError):
            socket.create_connection((address, running.server.port), timeout=2).close()


def test_welcome_then_frames(running: Running) -> None:
    with hello(running) as ws:
        welcome = receive(ws, "welcome")
        model = welcome["model"]
        assert len(model["dofs"]) == len(welcome["state"]["kd"])
        assert welcome["state"]["points"] == 20 and "humerus" in model["curves"]
        frame = receive(ws, "frame")
        assert len(frame["bones"]) == len(model["bones"])
        assert len(frame["q"]) == len(model["dofs"])


@pytest.mark.parametrize("first", [
    {"v": 1, "type": "hello", "token": "wrong-token"},
    {"v": 1, "type": "reset"},
    "not json at all",
])
def test_no_entry_without_the_token(running: Running, first: object) -> None:
    before = running.server.lab.state()
    with connect(running.server.url, open_timeout=10) as ws:
        ws.send(first if isinstance(first, str) else json.dumps(first))
        error = json.loads(ws.recv(timeout=10))
        assert error["type"] == "error"
        with pytest.raises(ConnectionClosed) as closed:
            while True:
                assert json.loads(ws.recv(timeout=10))["type"] != "frame"
        assert closed.value.rcvd is not None and closed.value.rcvd.code == 4401
    assert running.server.lab.state() == before


def malformed_messages(n: int, seed: int = 1) -> list[str | bytes]:
    """n messages the Lab must reject: the shared reject vectors, broken JSON, wrong types,
    unknown names, oversized and binary frames, random bytes."""
    rng = random.Random(seed)
    vectors = [json.dumps(c["message"]) for c in json.loads(VECTORS.read_text())["reject"]]
    semantic = [json.dumps(m) for m in (
        {"v": 1, "type": "set_point", "curve": "tail", "index": 0, "value": 1},
        {"v": 1, "type": "set_point", "curve": "humerus", "index": 25, "value": 1},
        {"v": 1, "type": "set_kd", "dof": "no_such.flex", "k": 1},
        {"v": 1, "type": "lock", "target": "tail", "locked": True},
        {"v": 1, "type": "load", "name": "never-saved"},
        {"v": 1, "type": "hello", "token": "test-token-123"},
    )]
    out: list[str | bytes] = []
    while len(out) < n:
        kind = rng.randrange(8)
        if kind == 0:
            out.append(rng.choice(vectors))
        elif kind == 1:
            out.append(rng.choice(semantic))
        elif kind == 2:
            text = rng.choice(vectors + semantic)
            out.append(text[:rng.randrange(1, len(text))])  # cut short
        elif kind == 3:
            out.append("".join(chr(rng.randrange(1, 0x2FFF)) for _ in range(rng.randrange(50))))
        elif kind == 4:
            out.append("[" * 100_000)  # deep nesting, also over the size limit
        elif kind == 5:
            out.append(json.dumps({"v": 1, "type": "set_curve", "curve": "humerus",
                                   "values": [0.0] * 20, "pad": "x" * 70_000}))
        elif kind == 6:
            out.append(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 64))))
        else:
            out.append(json.dumps({"v": 1, "type": "set_froude",
                                   "froude": rng.choice([0, -1, 1e9, "1", None, [], {}])}))
    return out


@pytest.mark.slow
def test_a_thousand_bad_messages_change_nothing(running: Running) -> None:
    lab = running.server.lab
    with hello(running) as ws:
        receive(ws, "welcome")
        before = json.dumps(lab.state(), sort_keys=True)
        bad = malformed_messages(1000)
        for i, m in enumerate(bad):
            if isinstance(m, str) and m.startswith("{") and i % 2:
                try:  # some carry an id: their error must carry it back
                    obj = json.loads(m)
                except ValueError:
                    continue
                if isinstance(obj, dict) and "id" not in obj:
                    bad[i] = json.dumps({**obj, "id": i})
        for m in bad:
            ws.send(m)
        errors = [receive(ws, "error", timeout=30) for _ in bad]
        assert len(errors) == 1000 and all(e["message"] for e in errors)
        with_id = [i for i, m in enumerate(bad) if isinstance(m, str) and f'"id": {i}' in m
                   and len(m) <= protocol.MAX_MESSAGE_BYTES]  # longer ones are not read
        assert with_id and all(errors[i].get("id") == i for i in with_id)
        assert json.dumps(lab.state(), sort_keys=True) == before
        ws.send(json.dumps({"v": 1, "type": "get_state", "id": 12345}))
        assert receive(ws, "state")["id"] == 12345  # still connected and served
        frame = receive(ws, "frame")
        assert frame["t"] > 0


def test_a_message_over_the_transport_limit_closes_only_that_client(running: Running) -> None:
    with hello(running) as ws, hello(running) as other:
        receive(ws, "welcome")
        receive(other, "welcome")
        ws.send("x" * (2 * 1024 * 1024))
        with pytest.raises(ConnectionClosed):
            while True:
                ws.recv(timeout=10)
        t0 = receive(other, "frame")["t"]
        assert receive(other, "frame")["t"] > t0


def test_two_clients_see_each_others_edits(running: Running) -> None:
    lab = running.server.lab
    with hello(running) as a, hello(running) as b:
        receive(a, "welcome")
        receive(b, "welcome")
        old = lab.kd["FL_elbow.flex"]
        a.send(json.dumps({"v": 1, "type": "set_kd", "dof": "FL_elbow.flex", "k": 123.0,
                           "id": 1}))
        assert receive(a, "ack")["id"] == 1
        assert receive(b, "state")["kd"]["FL_elbow.flex"] == [123.0, old[1]]
        a.send(json.dumps({"v": 1, "type": "set_kd", "dof": "FL_elbow.flex", "k": old[0],
                           "b": old[1]}))
        assert receive(b, "state")["kd"]["FL_elbow.flex"] == list(old)
        assert receive(a, "frame")["t"] < receive(b, "frame")["t"] + 1


def test_an_edit_is_in_the_next_frame(running: Running) -> None:
    with hello(running) as ws:
        receive(ws, "welcome")
        ws.send(json.dumps({"v": 1, "type": "pause", "paused": False, "id": 77}))
        assert receive(ws, "ack")["id"] == 77
        assert receive(ws, "frame")["applied"] == [77]  # the very next frame


def test_a_killed_client_leaves_the_server_running(running: Running) -> None:
    script = (
        "import json, sys\n"
        "from websockets.sync.client import connect\n"
        "ws = connect(sys.argv[1])\n"
        "ws.send(json.dumps({'v': 1, 'type': 'hello', 'token': 'test-token-123'}))\n"
        "for _ in range(30): ws.recv()\n"
        "print('streaming', flush=True)\n"
        "import time; time.sleep(60)\n")
    with hello(running) as watcher:
        receive(watcher, "welcome")
        child = subprocess.Popen([sys.executable, "-c", script, running.server.url],
                                 stdout=subprocess.PIPE, text=True)
        try:
            assert child.stdout.readline().strip() == "streaming"  # type: ignore[union-attr]
            assert len(running.server.clients) == 2
            os.kill(child.pid, signal.SIGKILL)
            child.wait(10)
        finally:
            child.kill()
        t0 = receive(watcher, "frame")["t"]
        end = time.monotonic() + 10
        while len(running.server.clients) > 1 and time.monotonic() < end:
            receive(watcher, "frame")
        assert len(running.server.clients) == 1  # the dead one is dropped
        assert receive(watcher, "frame")["t"] > t0


@pytest.mark.slow
def test_saved_motion_scores_the_same_in_simulate(running: Running,
                                                  capsys: pytest.CaptureFixture) -> None:
    lab = running.server.lab
    with hello(running) as ws:
        receive(ws, "welcome")
        edits = [
            {"type": "set_point", "curve": "humerus", "index": 5,
             "value": lab.curves["humerus"][5] + 5},
            {"type": "set_kd", "dof": "FL_elbow.flex", "k": lab.kd["FL_elbow.flex"][0] * 0.7},
            {"type": "set_froude", "froude": 0.8},
        ]
        for i, e in enumerate(edits):
            ws.send(json.dumps({"v": 1, "id": i, **e}))
            assert receive(ws, "ack")["id"] == i
        ws.send(json.dumps({"v": 1, "type": "score", "id": 50}))
        result = receive(ws, "score_result", timeout=120)
        assert result["id"] == 50 and result["valid"]
        ws.send(json.dumps({"v": 1, "type": "save", "name": "edited", "id": 51}))
        saved = receive(ws, "saved")
    words = shlex.split(saved["command"])
    assert words[:2] == ["muybridge", "simulate"]
    capsys.readouterr()
    assert cli_main([*words[1:], "--json"]) == 0
    simulated = json.loads(capsys.readouterr().out)
    assert simulated["fitness"] == pytest.approx(result["fitness"], rel=0.01)
    assert simulated["components"] == pytest.approx(result["components"], rel=0.01)
    text = Path(saved["gait_file"]).read_text()
    assert "\nDISC\n" in text
    # and the Lab reads its own save back
    running.call(lambda: lab.set_froude(1.0))
    running.call(lambda: running.server.load("edited"))
    assert lab.settings.froude == 0.8


@pytest.mark.slow
def test_evolve_from_here_then_adopt(running: Running) -> None:
    lab = running.server.lab
    with hello(running) as ws:
        receive(ws, "welcome")
        ws.send(json.dumps({"v": 1, "type": "evolve", "population": 6, "generations": 2,
                            "id": 3}))
        assert receive(ws, "ack")["id"] == 3
        evolved = receive(ws, "frame")
        while evolved.get("horse") != "evolved":
            evolved = receive(ws, "frame")
        progress = [receive(ws, "evolve_progress", timeout=120) for _ in range(3)]
        assert [p["generation"] for p in progress] == [0, 1, 2]
        assert progress[-1]["best"] <= progress[0]["best"]  # elitism
        done = receive(ws, "evolve_done", timeout=120)
        assert not done["stopped"]
        # the seed (the hand-made motion, fitted) is in generation 0: no worse than it
        assert done["evolved"]["fitness"] <= done["hand"]["fitness"] * 1.05
        ws.send(json.dumps({"v": 1, "type": "adopt", "id": 4}))
        assert receive(ws, "ack")["id"] == 4
        state = receive(ws, "state")
        assert state["exact"] and not state["evolved"]
    assert lab.exact is not None
    running.call(lambda: lab.set_point("humerus", 0, lab.curves["humerus"][0]))  # points again
    assert lab.exact is None


def test_cma_mode_streams_a_kinematic_horse_and_scores_edits(running: Running) -> None:
    with hello(running) as ws:
        receive(ws, "welcome")
        ws.send(json.dumps({"v": 1, "type": "cma", "enabled": True, "limb": "FL", "id": 1}))
        state = receive(ws, "state")  # the broadcast comes first, then the score
        first = receive(ws, "cma_result")
        assert first["id"] == 1 and first["valid"]
        frame = receive(ws, "frame")
        while frame["horse"] != "cma":
            frame = receive(ws, "frame")
        text = state["cma"]["curves"]["humerus"]
        assert text.startswith("START ") and text.endswith(" END")
        # (this trot's fore hooves never reach the ground with the trunk held at its standing
        # height: the fore components are at their cap, so edit a hind curve)
        ws.send(json.dumps({"v": 1, "type": "cma_set_curve", "curve": "femur",
                            "piecewise": "START 0 MAX 30 0.3 MIN -20 0.8 WAVE 0 1 END",
                            "id": 2}))
        assert receive(ws, "cma_result")["score"] != first["score"]
        ws.send(json.dumps({"v": 1, "type": "cma_set_curve", "curve": "humerus",
                            "piecewise": "START 0 MAX -20 0.3 END", "id": 3}))
        assert "MAX value -20 is below" in receive(ws, "error")["message"]
        ws.send(json.dumps({"v": 1, "type": "cma", "enabled": False, "id": 4}))
        assert receive(ws, "state")["cma"] is None
