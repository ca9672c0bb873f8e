"""Write data/dog/german_shepherd.horse and its spring-damper file from data/dog/sources.toml.

    .venv/bin/python tools/build_dog_model.py [--check]

The KD file is derived for the dog by `muybridge.sim.kd_derive` (as tools/derive_kd.py does for
the horse). `--check` exits 1 when the committed files differ from what would be written.
"""

from __future__ import annotations

import argparse
import sys

from muybridge.fileio import write_text_atomic
from muybridge.model import build_skeleton, format_model_file
from muybridge.morph.dog import DOG_KD, DOG_MODEL, build_dog_model, dog_header
from muybridge.sim.kd import format_kd
from muybridge.sim.kd_derive import derive_kd


def texts() -> tuple[str, str]:
    mf = build_dog_model()
    sk = build_skeleton(mf)
    rules, _ = derive_kd(sk)
    model = dog_header() + format_model_file(mf)
    kd = format_kd(rules, f"Spring-dampers (thesis eq 5.3) for {DOG_MODEL.name}, derived by "
                          "muybridge.sim.kd_derive\n(0.5 deg stance deflection, 4 Hz unloaded "
                          "joints, damping ratio 1); written by tools/build_dog_model.py.")
    return model, kd


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true")
    a = p.parse_args()
    model, kd = texts()
    if a.check:
        stale = [str(f) for f, t in ((DOG_MODEL, model), (DOG_KD, kd))
                 if not f.exists() or f.read_text(encoding="utf-8") != t]
        if stale:
            print("out of date: " + ", ".join(stale))
            return 1
        print("up to date")
        return 0
    write_text_atomic(DOG_MODEL, model)
    write_text_atomic(DOG_KD, kd)
    print(f"wrote {DOG_MODEL} and {DOG_KD}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
