"""`muybridge lab serve`: the Motion Lab's physics service (thesis ch. 7; docs/lab-protocol.md)."""

from __future__ import annotations

import argparse
import asyncio
import os
import signal
from pathlib import Path

from ..errors import ConfigError
from . import CommandResult, add_profile_flag


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("lab", help="the Motion Lab: the physics horse live, edited by hand",
                       description="The Motion Lab (thesis ch. 7, MDDE and CMA). `serve` runs "
                                   "the physics horse in real time behind a WebSocket on "
                                   "127.0.0.1 for the Godot Lab (godot_project/scenes/lab.tscn)"
                                   " and scripts; protocol in docs/lab-protocol.md.")
    lab_sub = p.add_subparsers(dest="lab_command", required=True, metavar="COMMAND")
    s = lab_sub.add_parser("serve", help="run the physics service",
                           description="Run the physics horse in real time and stream it at "
                                       "60 Hz to every client that says hello with the token.")
    s.add_argument("--port", type=int, default=0, help="TCP port on 127.0.0.1 (default: a "
                   "free one)")
    s.add_argument("--gait-file", metavar="FILE", help="motion to start from (default: the "
                   "seed trot, data/seed/trot.gait)")
    s.add_argument("--gait", default="trot", help="gait pattern (walk, trot, canter, gallop)")
    s.add_argument("--froude", type=float, default=1.0, help="Froude number (default 1.0)")
    add_profile_flag(s)
    s.add_argument("--model", metavar="FILE", help="horse model file (default: Dutch Warmblood)")
    s.add_argument("--kd", metavar="FILE", help="spring-damper file (default: the model's)")
    s.add_argument("--points", type=int, default=20,
                   help="data points per curve (default 20, the MDDE's)")
    s.add_argument("--save-dir", metavar="DIR", type=Path, default=Path("lab-saves"),
                   help="where save / load keep motions (default ./lab-saves)")
    s.add_argument("--token", help="the token clients must send (default: a random one)")
    s.add_argument("--info-file", metavar="FILE",
                   help="write {url, port, token, pid} here (mode 0600) once listening")
    s.add_argument("--parent-pid", type=int, metavar="PID",
                   help="stop when process PID is gone (the Godot Lab that started it)")
    s.set_defaults(handler=serve)


def serve(args: argparse.Namespace) -> CommandResult:
    from ..lab.live import LivePhysics
    from ..lab.server import LabServer, write_info_file

    if not 0 <= args.port <= 65535:
        raise ConfigError(f"--port {args.port} is out of range")
    if args.token is not None and not 8 <= len(args.token) <= 256:
        raise ConfigError("--token must be 8..256 characters")
    lab = LivePhysics(args.gait_file, gait=args.gait, froude=args.froude, model=args.model,
                      kd=args.kd, points=args.points, profile=args.profile)
    server = LabServer(lab, args.save_dir, token=args.token, port=args.port)

    def ready(s: LabServer) -> None:
        if args.info_file:
            write_info_file(args.info_file, s)
        print(f"lab: {s.url} token {s.token}", flush=True)

    async def watch_parent(pid: int) -> None:
        while True:
            await asyncio.sleep(1.0)
            try:
                os.kill(pid, 0)
            except ProcessLookupError:
                server.stop()
                return
            except PermissionError:  # alive, another user's: keep going
                pass

    async def main() -> None:
        loop = asyncio.get_running_loop()
        for sig in (signal.SIGINT, signal.SIGTERM):
            loop.add_signal_handler(sig, server.stop)
        watcher = (asyncio.create_task(watch_parent(args.parent_pid))
                   if args.parent_pid else None)
        await server.serve(ready)
        if watcher is not None:
            watcher.cancel()

    try:
        asyncio.run(main())
    except OSError as exc:
        raise ConfigError(f"cannot listen on 127.0.0.1:{args.port}: {exc.strerror}") from None
    finally:
        if args.info_file:
            Path(args.info_file).unlink(missing_ok=True)
    return CommandResult(data={"frames_sent": server.frames_sent},
                         text=f"lab: stopped after {server.frames_sent} frames")
