"""Herds (thesis §9.2.5): horse morphologies of given ages and sexes, each with spring-dampers and
motion optimised for it (the sequential approach of §9.2.3), exported for Godot and DCC tools.

`export_member` writes one morphology's files into a herd directory:

    NAME.horse, NAME.kd     the VMS model and its spring-damper file (sim/kd.py format)
    NAME.GAIT.gait          its motion (App. C.1.1)
    NAME.gaits.json         its gait library (format muybridge-gait-library 1, unchanged)
    NAME.usda               its USD stage (when the USD exporter is available)

and `herd_manifest.write_herd` lists them in `herd.json`. The optimisation that produces the
motion and coefficients is `morph.study` (`muybridge herd` wires the two).
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

from ..model import ModelFile, build_skeleton, format_model_file
from ..sim.kd import KdFile
from .herd_manifest import HerdMember
from .kd import write_kd

# coat colours (linear RGB-ish albedo), darkening with age; fillies chestnut, colts bay
_COATS = {"filly": (0.62, 0.36, 0.18), "colt": (0.42, 0.26, 0.15), "adult": (0.3, 0.2, 0.14)}


def coat(sex: str, age_weeks: float | None) -> tuple[float, float, float]:
    base = _COATS.get(sex, _COATS["adult"])
    if age_weeks is None:
        return base
    light = max(0.0, min(1.0, 1.0 - age_weeks / 84.0)) * 0.35  # foals lighter
    return tuple(round(c + (1.0 - c) * light, 4) for c in base)  # type: ignore[return-value]


def member_name(sex: str, age_weeks: float) -> str:
    return f"{sex}_{age_weeks:g}w".replace(".", "_")


def member_label(sex: str, age_weeks: float | None) -> str:
    return f"{age_weeks:g}-week {sex}" if age_weeks is not None else "adult"


def export_member(out: Path, name: str, label: str, age_weeks: float | None, sex: str,
                  model: ModelFile, kd: KdFile, motion: Path, *, gait: str = "trot",
                  count: int = 4, optimisation: dict[str, Any] | None = None,
                  header: str = "", usd: bool = True) -> HerdMember:
    """Write one member's files (module doc) and return its manifest entry."""
    from dataclasses import replace

    from ..export.library import write_library
    from ..fileio import write_text_atomic
    from ..kgts.build import build_kgts_data

    out.mkdir(parents=True, exist_ok=True)
    model_path, kd_path = out / f"{name}.horse", out / f"{name}.kd"
    motion_path = out / f"{name}.{gait}.gait"
    mf = replace(model, kd_file=kd_path.name, model=name.upper())
    write_kd(kd_path, kd, f"Spring-dampers for {name} ({label}), written by muybridge herd.")
    write_text_atomic(model_path, header + format_model_file(mf))
    if Path(motion).resolve() != motion_path.resolve():
        shutil.copyfile(motion, motion_path)
    sk = build_skeleton(mf)
    data = build_kgts_data(skeleton=sk, model_path=model_path,
                           motion_files={gait: motion_path})
    library = out / f"{name}.gaits.json"
    write_library(library, data, sk)
    usd_name = None
    if usd:
        usd_name = export_usd(out / f"{name}.usda", sk, motion_path, gait)
    return HerdMember(name=name, label=label, age_weeks=age_weeks, sex=sex,
                      library=library.name, model=model_path.name, kd=kd_path.name,
                      motion=motion_path.name, usd=usd_name, hip_height=sk.hip_height,
                      mass=sk.total_mass, count=count, colour=coat(sex, age_weeks),
                      optimisation=optimisation or {})


def export_usd(path: Path, skeleton: Any, motion: Path, gait: str,
               froude: float = 1.8) -> str | None:
    """The member's USD stage: its skeleton and body with one cycle of its motion at `froude`
    (`muybridge.export.usd`, UsdSkel), reopened and checked; None when this checkout has no USD
    exporter."""
    try:
        from ..export import usd as usd_export
    except ImportError:
        return None
    from ..motion.gaitfile import load_gait

    clip = usd_export.gait_cycle_clip(skeleton, gait, load_gait(motion), froude=froude)
    usd_export.write_usd(path, skeleton, [clip],
                         comment=f"{skeleton.name}: {gait} optimised for this morphology "
                                 "(muybridge herd, thesis 9.2)")
    check = usd_export.check_usd(path)
    if not check.ok:
        from .herd_manifest import HerdError

        raise HerdError(f"USD check failed: {'; '.join(check.errors)}", file=path)
    return path.name

def run_herd(out: Path, *, ages: list[float], sexes: list[str], settings: Any,
             base_gait: str | Path, count: int = 4, usd: bool = True,
             install: Path | None = None, progress: bool = True) -> dict[str, Any]:
    """Every (age, sex) model: the VMS model, the s-d scan, the sequential optimisation
    (s-d GE, then motion GE; `morph.study`), a stand/trot check, and its herd files; then
    herd.json. `install`: also copy the herd into that directory (the Godot project's)."""
    from ..fileio import write_json_atomic
    from ..model import DEFAULT_MODEL, parse_model_file
    from ..model.allometry import load_growth_table, morph_model
    from ..motion.gaitfile import load_gait
    from ..runinfo import write_run_json
    from ..sim.kd import load_kd
    from .herd_manifest import write_herd
    from .sd import check_model
    from .study import scan_stage, sequential, write_model

    out.mkdir(parents=True, exist_ok=True)
    write_run_json(out, {"settings": settings.to_dict(), "ages": ages, "sexes": sexes,
                         "count": count, "base_gait": str(base_gait)}, settings.seed)
    base = parse_model_file(DEFAULT_MODEL)
    base_kd = load_kd(build_skeleton(base).kd_file)  # type: ignore[arg-type]
    table = load_growth_table()
    work = out / "optimisation"
    members: list[HerdMember] = []
    checks = {}
    for age in ages:
        for sex in sexes:
            name = member_name(sex, age)
            morph = morph_model(base, age, sex, table, name=name.upper())
            mdir = work / name
            model_path = write_model(mdir, morph.model, name)
            scan = scan_stage(mdir / "scan", model_path, base_kd, base_gait, settings)
            seq = sequential(mdir / "seq", model_path, scan, base_gait, settings,
                             progress=progress)
            kd = load_kd(seq["kd"])
            verify = settings.sim().with_(cycles=max(settings.cycles, 6))
            check = check_model(morph.skeleton, kd, load_gait(seq["gait"]), verify,
                                settings.fitness_weights())
            checks[name] = check
            hh = morph.comparison()["hip_height"]
            opt = {"scan_scale": scan["best_scale"], "sd_score": seq["sd"]["best_score"],
                   "motion_score": seq["motion"]["best_score"], "stands": check["stands"],
                   "trots": check["trots"], "in_range": check["in_range"],
                   "verify_fitness": check["fitness"], "duty_factor": check["duty_factor"],
                   "stride_length": check["stride_length"], "predicted": check["predicted"],
                   "hip_height_predicted": hh["predicted"]}
            members.append(export_member(out, name, member_label(sex, age), age, sex,
                                         morph.model, kd, Path(seq["gait"]),
                                         gait=settings.gait, count=count, optimisation=opt,
                                         usd=usd))
    doc = write_herd(out / "herd.json", members, gait=settings.gait, froude=1.8,
                     provenance={"base_model": str(DEFAULT_MODEL.name),
                                 "growth_table": "allometry_thoroughbred.toml (Table 9.1)",
                                 "settings": settings.to_dict()})
    write_json_atomic(out / "checks.json", checks)
    if install is not None:
        install.mkdir(parents=True, exist_ok=True)
        for p in install.iterdir():
            if p.is_file():
                p.unlink()
        for m in members:
            for f in (m.library, m.model, m.kd, m.motion, m.usd):
                if f:
                    shutil.copyfile(out / f, install / f)
        shutil.copyfile(out / "herd.json", install / "herd.json")
    return {"out": str(out), "manifest": str(out / "herd.json"), "members": doc["members"],
            "horses": sum(m.count for m in members), "installed": str(install) if install
            else None}
