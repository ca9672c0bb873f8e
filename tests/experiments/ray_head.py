"""A private Ray cluster on loopback for the tests (run as a subprocess, not a test module).

Starts Ray in this process (`ray.init`, 127.0.0.1), prints its GCS address on stdout, and
shuts it down (every Ray process it started) when its stdin closes."""

from __future__ import annotations

import os
import sys

import ray

if __name__ == "__main__":
    optimizer = os.path.join(os.path.dirname(__file__), "..", "..", "optimizer")
    # address="local": our own cluster, even if another was `ray start`ed on this machine
    ray.init(address="local", num_cpus=2, include_dashboard=False, _node_ip_address="127.0.0.1",
             log_to_driver=False,
             runtime_env={"env_vars": {"PYTHONPATH": os.path.abspath(optimizer)}})
    print(ray.get_runtime_context().gcs_address, flush=True)
    sys.stdin.read()  # until the test closes our stdin
    ray.shutdown()
