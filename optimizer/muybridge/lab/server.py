"""The Motion Lab service: `LivePhysics` in real time behind a loopback WebSocket
(docs/lab-protocol.md).

One asyncio loop does everything but scoring: it steps the physics 1/60 s per frame on the
wall clock, broadcasts the frame, and between frames handles client messages, so an edit is
in force from the next physics step (latency: one frame at most, plus the socket). Scoring
re-simulates the motion the way `muybridge simulate` does, in a worker thread (MuJoCo releases
the GIL), and replies when done; the live horse keeps running meanwhile.
"""

from __future__ import annotations

import asyncio
import contextlib
import hmac
import json
import os
import re
import secrets
import time
import tomllib
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..errors import MuybridgeError
from ..fitness.physics import PhysicsFitness
from ..motion.gaitfile import GaitFileError, load_gait, write_gait
from ..sim.kd import KdFileError, format_kd, load_kd
from . import protocol
from .cma import CmaMode
from .evolve import Evolution
from .live import FRAME_RATE, LabError, LabSettings, LivePhysics, sample_motion
from .protocol import ProtocolError, reply

HOST = "127.0.0.1"  # never beyond the machine: the token guards against other local users
HELLO_TIMEOUT = 10.0  # s a connection may wait before its hello
CLOSE_UNAUTHORISED = 4401
TRANSPORT_LIMIT = 1024 * 1024  # larger frames close the connection (1009) in websockets
MAX_LAG = 0.25  # s behind the wall clock after which the physics stops catching up


class LabServer:
    def __init__(self, lab: LivePhysics, save_dir: str | Path, token: str | None = None,
                 port: int = 0) -> None:
        self.lab = lab
        self.save_dir = Path(save_dir)
        self.token = token or secrets.token_hex(16)
        self.port = port
        self.clients: set[Any] = set()
        self.frames_sent = 0
        self.errors_sent = 0
        self._stop: asyncio.Event | None = None
        self._scoring: set[asyncio.Future] = set()
        self.cma: CmaMode | None = None  # CMA mode while it is on
        # evolve from here: the run (one at a time) and the horse that shows its best
        self.evolution: Evolution | None = None
        self.evolved: LivePhysics | None = None
        self.evolved_motion: Any = None

    # ---- running ------------------------------------------------------------------------
    async def serve(self, ready: Callable[[LabServer], None] | None = None) -> None:
        """Listen on 127.0.0.1 and run until `stop()`; `ready` is called once listening (with
        `self.port` set to the real port)."""
        from websockets.asyncio.server import serve

        self._stop = asyncio.Event()
        # close_timeout: on stop, a client that does not answer the close handshake holds the
        # shutdown up for at most this long (websockets' default is 10 s per connection)
        async with serve(self._connection, HOST, self.port, max_size=TRANSPORT_LIMIT,
                         ping_interval=20, ping_timeout=20, close_timeout=1) as server:
            self.port = next(iter(server.sockets)).getsockname()[1]
            if ready is not None:
                ready(self)
            physics = asyncio.create_task(self._physics_loop())
            await self._stop.wait()
            physics.cancel()
            if self.evolution is not None:
                self.evolution.stop()
            for job in list(self._scoring):
                job.cancel()

    def stop(self) -> None:
        if self._stop is not None:
            self._stop.set()

    @property
    def url(self) -> str:
        return f"ws://{HOST}:{self.port}/"

    async def _physics_loop(self) -> None:
        from websockets.asyncio.server import broadcast

        loop = asyncio.get_running_loop()
        period = 1.0 / FRAME_RATE
        next_time = loop.time()
        while True:
            horses = [("hand", self.lab)] + ([("evolved", self.evolved)] if self.evolved
                                             else [])
            if self.cma is not None:
                horses.append(("cma", self.cma))
            for name, horse in horses:
                horse.advance(period)
                frame = horse.frame()
                frame["horse"] = name
                if self.clients:  # a slow client misses frames, nobody waits
                    broadcast(self.clients, protocol.encode(frame))
            if self.clients:
                self.frames_sent += 1
            next_time += period
            delay = next_time - loop.time()
            if delay < -MAX_LAG:  # far behind (a paused process): start the clock again
                next_time = loop.time()
                delay = 0.0
            await asyncio.sleep(max(0.0, delay))

    # ---- one client -------------------------------------------------------------------
    async def _connection(self, ws: Any) -> None:
        try:
            first = await asyncio.wait_for(ws.recv(), HELLO_TIMEOUT)
        except (TimeoutError, Exception):  # noqa: BLE001 - gone or silent: just close
            await ws.close(CLOSE_UNAUTHORISED, "no hello")
            return
        try:
            hello = protocol.parse(first)
            if hello["type"] != "hello":
                raise ProtocolError("the first message must be hello with the token")
            if not hmac.compare_digest(str(hello["token"]).encode(), self.token.encode()):
                raise ProtocolError("wrong token")
        except LabError as exc:
            await self._send(ws, reply("error", None, message=exc.message))
            await ws.close(CLOSE_UNAUTHORISED, "unauthorised")
            return
        await self._send(ws, reply("welcome", hello.get("id"), version=protocol.VERSION,
                                   model={**self.lab.model_info(),
                                          "save_dir": str(self.save_dir)},
                                   state=self.state()))
        self.clients.add(ws)
        try:
            async for text in ws:
                await self._message(ws, text)
        except Exception:  # noqa: BLE001 - a connection that breaks only ends itself
            pass
        finally:
            self.clients.discard(ws)

    async def _message(self, ws: Any, text: str | bytes) -> None:
        message_id = None
        try:
            message_id = _peek_id(text)
            message = protocol.parse(text)
            kind = message["type"]
            if kind == "hello":
                raise ProtocolError("already authenticated")
            if kind == "get_state":
                await self._send(ws, reply("state", message_id, **self.state()))
            elif kind == "score":
                self._start_score(ws, message_id)
            elif kind in ("cma", "cma_set_curve", "cma_apply"):
                self._cma_message(message)
                self._after_edit(message_id)
                await self._ack(ws, message_id, kind)
                self._broadcast_state()
                if self.cma is not None and kind != "cma_apply":
                    self._broadcast(reply("cma_result", message_id, **self.cma.score()))
            elif kind in ("evolve", "evolve_stop", "adopt", "discard"):
                self._evolve_message(message)
                self._after_edit(message_id)
                await self._ack(ws, message_id, kind)
                self._broadcast_state()
            elif kind == "save":
                await self._send(ws, reply("saved", message_id, **self.save(message["name"])))
            elif kind == "load":
                self.load(message["name"])
                self._after_edit(message_id)
                await self._ack(ws, message_id, kind)
                self._broadcast_state()
            else:
                apply_edit(self.lab, message)
                self._after_edit(message_id)
                await self._ack(ws, message_id, kind)
                self._broadcast_state()
        except MuybridgeError as exc:  # the user's mistake, or a file that cannot be read
            self.errors_sent += 1
            await self._send(ws, reply("error", message_id, message=exc.message
                                       + (f" ({exc.hint})" if exc.hint else "")))
        except Exception as exc:  # noqa: BLE001 - a bug here must not drop the client
            self.errors_sent += 1
            traceback.print_exc()
            await self._send(ws, reply("error", message_id,
                                       message=f"internal error: {type(exc).__name__}: {exc}"))

    def state(self) -> dict[str, Any]:
        """The `state` message's fields: the Lab's settings and the evolution's."""
        return {**self.lab.state(), "evolving": self.evolution is not None,
                "evolved": self.evolved is not None,
                "cma": None if self.cma is None else self.cma.state()}

    # ---- CMA mode --------------------------------------------------------------------
    def _cma_message(self, m: dict[str, Any]) -> None:
        kind = m["type"]
        if kind == "cma":
            if not m["enabled"]:
                self.cma = None
            elif self.cma is None:
                self.cma = CmaMode(self.lab, m.get("limb", "FL"))
            elif "limb" in m:
                self.cma.set_limb(m["limb"])
            return
        if self.cma is None:
            raise LabError("CMA mode is off: send cma with enabled true first")
        if kind == "cma_set_curve":
            self.cma.set_curve(m["curve"], m["piecewise"])
        else:  # cma_apply: the piecewise curves drive the physics horse
            self.lab.set_motion(self.cma.motion())

    def _after_edit(self, message_id: int | None) -> None:
        if message_id is not None:
            self.lab.mark_applied(message_id)

    def _broadcast_state(self) -> None:
        self._broadcast(reply("state", None, **self.state()))

    def _broadcast(self, message: dict[str, Any]) -> None:
        from websockets.asyncio.server import broadcast

        broadcast(self.clients, protocol.encode(message))

    # ---- evolve from here ----------------------------------------------------------------
    def _evolve_message(self, m: dict[str, Any]) -> None:
        kind = m["type"]
        if kind == "evolve":
            self._start_evolution(m.get("population", 20), m.get("generations", 10),
                                  m.get("seed", 1))
        elif kind == "evolve_stop":
            if self.evolution is None:
                raise LabError("no evolution is running")
            self.evolution.stop()
        elif kind == "adopt":
            if self.evolution is not None:
                raise LabError("the evolution is still running: stop it or wait for its end")
            if self.evolved_motion is None:
                raise LabError("nothing to adopt: evolve first")
            self.lab.set_motion(self.evolved_motion)
            self.evolved = self.evolved_motion = None
        else:  # discard
            if self.evolution is not None:
                self.evolution.stop()
            self.evolved = self.evolved_motion = None

    def _start_evolution(self, population: int, generations: int, seed: int) -> None:
        if self.evolution is not None:
            raise LabError("an evolution is already running")
        workdir = self.save_dir / time.strftime("evolve-%Y%m%d-%H%M%S")
        n = 1
        while workdir.exists():
            n += 1
            workdir = self.save_dir / time.strftime(f"evolve-%Y%m%d-%H%M%S-{n}")
        evolution = Evolution(self.lab, workdir, population=population,
                              generations=generations, seed=seed)
        hand_motion, hand_config = self.lab.gait_motion(), self.lab.score_config()
        kd, model = dict(self.lab.kd), self.lab.skeleton
        self.evolution = evolution
        self.evolved = self.lab.clone()
        self.evolved_motion = None
        loop = asyncio.get_running_loop()

        def progress(g: Any) -> None:  # in the GE thread
            loop.call_soon_threadsafe(self._evolve_progress, evolution, g)

        async def run() -> None:
            try:
                result = await asyncio.to_thread(evolution.run, progress)
                done: dict[str, Any] = {"stopped": result["stopped"],
                                        "run_dir": str(workdir / "run")}
                if result["best_motion"] is not None:
                    hand, evolved = await asyncio.to_thread(
                        lambda: (score_motion(hand_motion, hand_config, kd, model),
                                 score_motion(result["best_motion"], hand_config, kd, model)))
                    done.update(hand=hand, evolved=evolved,
                                evolution_score=result["best_score"],
                                better=evolved["fitness"] < hand["fitness"])
                    if self.evolution is evolution and self.evolved is not None:
                        self.evolved_motion = result["best_motion"]
                        self.evolved.set_motion(result["best_motion"])
                self._broadcast(reply("evolve_done", None, **done))
            except Exception as exc:  # noqa: BLE001 - reported to the user, the Lab goes on
                text = exc.message if isinstance(exc, LabError) else \
                    f"{type(exc).__name__}: {exc}"
                self._broadcast(reply("error", None, message=f"evolve: {text}"))
            finally:
                if self.evolution is evolution:
                    self.evolution = None
                self._broadcast_state()

        job = asyncio.ensure_future(run())
        self._scoring.add(job)
        job.add_done_callback(self._scoring.discard)

    def _evolve_progress(self, evolution: Any, g: Any) -> None:
        if evolution is not self.evolution:
            return  # a run that was discarded
        if g.motion is not None and self.evolved is not None:
            self.evolved_motion = g.motion
            self.evolved.set_motion(g.motion)
        self._broadcast(reply("evolve_progress", None, generation=g.generation,
                              generations=g.generations, best=g.best, average=g.average))

    async def _ack(self, ws: Any, message_id: int | None, kind: str) -> None:
        # an ack answers a message by its id: one sent without an id gets none
        if message_id is not None:
            await self._send(ws, reply("ack", message_id, of=kind))

    @staticmethod
    async def _send(ws: Any, message: dict[str, Any]) -> None:
        # a client that went away: its own handler ends it
        with contextlib.suppress(Exception):
            await ws.send(protocol.encode(message))

    # ---- scoring, saving, loading -----------------------------------------------------
    def _start_score(self, ws: Any, message_id: int | None) -> None:
        gait, config, kd = self.lab.gait_motion(), self.lab.score_config(), dict(self.lab.kd)
        model = self.lab.skeleton

        async def run() -> None:
            try:
                result = await asyncio.to_thread(score_motion, gait, config, kd, model)
                await self._send(ws, reply("score_result", message_id, **result))
            except LabError as exc:
                await self._send(ws, reply("error", message_id, message=exc.message))

        job = asyncio.ensure_future(run())
        self._scoring.add(job)
        job.add_done_callback(self._scoring.discard)

    def save(self, name: str) -> dict[str, str]:
        _check_name(name)
        lab = self.lab
        self.save_dir.mkdir(parents=True, exist_ok=True)
        gait_file = self.save_dir / f"{name}.gait"
        kd_file = self.save_dir / f"{name}.kd"
        lab_file = self.save_dir / f"{name}.lab.toml"
        s = lab.settings
        write_gait(gait_file, lab.gait_motion(), comments=[
            f"Motion Lab save {name!r}: {lab.points} data points per curve (phases i/"
            f"{lab.points}), degrees; read through their periodic cubic B-spline (§7.2.2)."])
        rules = [(dof, k, b) for dof, (k, b) in lab.kd.items()]
        kd_file.write_text(format_kd(rules, f"Motion Lab save {name!r}"), encoding="utf-8")
        command = simulate_command(gait_file, kd_file, s, lab.score_config().offsets)
        lab_file.write_text(
            f"# Motion Lab save {name!r}; reproduce its score with:\n# {command}\n"
            f'gait = "{s.gait}"\nfroude = {s.froude!r}\nprofile = "{s.profile}"\n'
            f"offsets = [{', '.join(repr(o) for o in s.offsets)}]\n"
            f'balance = "{s.balance}"\ntimestep = {s.timestep!r}\nfriction = {s.friction!r}\n'
            f'gait_file = "{gait_file.name}"\nkd_file = "{kd_file.name}"\n', encoding="utf-8")
        return {"gait_file": str(gait_file), "kd_file": str(kd_file),
                "lab_file": str(lab_file), "command": command}

    def load(self, name: str) -> None:
        _check_name(name)
        lab_file = self.save_dir / f"{name}.lab.toml"
        try:
            table = tomllib.loads(lab_file.read_text(encoding="utf-8"))
            motion = load_gait(self.save_dir / str(table["gait_file"]))
            kd = load_kd(self.save_dir / str(table["kd_file"])).coefficients(self.lab.skeleton)
            settings = LabSettings(
                gait=str(table["gait"]), froude=float(table["froude"]),
                offsets=tuple(float(o) for o in table["offsets"]),  # type: ignore[arg-type]
                balance=str(table["balance"]), timestep=float(table["timestep"]),
                friction=float(table["friction"]), profile=str(table["profile"]))
        except FileNotFoundError as exc:
            raise LabError(f"no saved motion {name!r} in {self.save_dir}: {exc.filename}"
                           ) from None
        except (OSError, tomllib.TOMLDecodeError, KeyError, TypeError, ValueError) as exc:
            raise LabError(f"{lab_file}: cannot read it: {exc}") from None
        except (GaitFileError, KdFileError) as exc:
            raise LabError(str(exc)) from None
        if motion.symmetry != self.lab.symmetry:
            raise LabError(f"{name}: a {motion.symmetry} motion; the Lab runs a "
                           f"{self.lab.symmetry} one")
        lab = self.lab
        lab.set_gait(settings.gait)
        lab.set_offsets(settings.offsets)
        lab.set_froude(settings.froude)
        lab.set_balance(settings.balance)
        lab.set_physics(timestep=settings.timestep, friction=settings.friction)
        for dof, (k, b) in kd.items():
            lab.set_kd(dof, k, b)
        for curve, values in sample_motion(motion, lab.points).items():
            lab.set_curve(curve, values)
        lab.reset()


def apply_edit(lab: LivePhysics, m: dict[str, Any]) -> None:
    """Apply one (checked) edit message to the live physics."""
    kind = m["type"]
    if kind == "set_point":
        lab.set_point(m["curve"], m["index"], m["value"])
    elif kind == "set_curve":
        lab.set_curve(m["curve"], m["values"])
    elif kind == "set_kd":
        lab.set_kd(m["dof"], m.get("k"), m.get("b"))
    elif kind == "set_gait":
        lab.set_gait(m["gait"])
    elif kind == "set_offsets":
        lab.set_offsets(m["offsets"])
    elif kind == "set_froude":
        lab.set_froude(m["froude"])
    elif kind == "set_balance":
        lab.set_balance(m["mode"])
    elif kind == "set_physics":
        lab.set_physics(m.get("timestep"), m.get("friction"))
    elif kind == "lock":
        lab.lock(m["target"], m["locked"])
    elif kind == "turn":
        lab.turn(m["degrees"])
    elif kind == "reset":
        lab.reset()
    elif kind == "pause":
        lab.pause(m["paused"])
    else:  # a type the schema knows and this function does not: a bug here, not the client's
        raise LabError(f"{kind} is not an edit")


def score_motion(gait: object, config: Any, kd: dict[str, tuple[float, float]],
                 skeleton: Any) -> dict[str, Any]:
    """Simulate and score like `muybridge simulate` (the batch physics path)."""
    start = time.perf_counter()
    with PhysicsFitness(config, skeleton=skeleton, kd=kd) as fitness:
        measured, _ = fitness.simulator.run_traced(gait)
        ev = fitness.rescore(measured)
        pred = fitness.predictions
    m = measured
    return {
        "fitness": ev.fitness, "valid": ev.valid, "invalid_reason": ev.invalid_reason,
        "out_of_range": ev.out_of_range, "components": ev.components, "errors": ev.errors,
        "measured": {"duty_factor": m.duty_factor, "stride_length": m.stride_length,
                     "velocity": m.velocity, "energy_per_cycle": m.energy_per_cycle},
        "predicted": {"velocity": pred.velocity, "stride_length": pred.stride_length,
                      "stride_frequency": pred.stride_frequency,
                      "duty_factor_fore": pred.duty_fore, "duty_factor_hind": pred.duty_hind},
        "seconds": time.perf_counter() - start,
    }


def simulate_command(gait_file: Path, kd_file: Path, s: LabSettings,
                     offsets: tuple[float, ...] | None) -> str:
    parts = ["muybridge", "simulate", str(gait_file), "--kd", str(kd_file), "--gait", s.gait,
             "--froude", repr(s.froude), "--profile", s.profile]
    if offsets is not None:
        parts += ["--offsets", ",".join(repr(o) for o in offsets)]
    if s.balance == "off":
        parts.append("--no-balance")
    if s.timestep != 0.002:
        parts += ["--dt", repr(s.timestep)]
    if s.friction != 1.0:
        parts += ["--friction", repr(s.friction)]
    return " ".join(parts)


def _check_name(name: str) -> None:
    """A save name is a bare file name: never a path, never a line break (the schema's `$`
    lets a trailing newline through in Python's re)."""
    if not re.fullmatch(r"[A-Za-z0-9_-]{1,64}", name):
        raise ProtocolError(f"bad save name {name!r}: 1-64 of A-Z a-z 0-9 _ -")


def _peek_id(text: str | bytes) -> int | None:
    """The message's id if it has a usable one, so even a rejected message's error carries it."""
    if not isinstance(text, str) or len(text) > protocol.MAX_MESSAGE_BYTES:
        return None
    try:
        value = json.loads(text).get("id")
    except (ValueError, AttributeError, RecursionError):
        return None
    if isinstance(value, float) and value.is_integer():  # JSON 7.0 is the integer 7
        value = int(value)
    return value if isinstance(value, int) and not isinstance(value, bool) and value >= 0 \
        else None


def write_info_file(path: str | Path, server: LabServer) -> None:
    """{url, port, token, pid}, readable by this user only (the token is a secret)."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_name(p.name + ".tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w", encoding="utf-8") as f:
        json.dump({"url": server.url, "port": server.port, "token": server.token,
                   "pid": os.getpid()}, f)
    os.replace(tmp, p)
