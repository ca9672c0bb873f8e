"""Herds (thesis §9.2.5): horse morphologies of given ages and sexes, each with spring-dampers and
motion optimised for it (the sequential approach of §9.2.3), exported for Godot and DCC tools.

`export_member` writes one morphology's files into a herd directory:

    NAME.horse, NAME.kd     the VMS model and its spring-damper file (sim/kd.py format)
    NAME.GAIT.gait          its motion (App. C.1.1)
    NAME.gaits.json         its gait library (format muybridge-gait-library 1, unchanged)
    NAME.usda               its USD stage (when the USD exporter is available)
    NAME.glb                its skinned body (`export_body`), which the Godot herd draws

and, for the whole herd, `herd.usda`: one stage with every member's stage as a payload
`count` times, side by side (one row per morphology), and `report.md` (`herd_report`).

and `herd_manifest.write_herd` lists them in `herd.json`. The optimisation that produces the
motion and coefficients is `morph.study` (`muybridge herd` wires the two).
"""

from __future__ import annotations

import json
import math
import shutil
from dataclasses import replace
from pathlib import Path
from typing import Any

from ..body.mesh import build_body
from ..export import usd as usd_export
from ..export.gltf import read_gltf, write_gltf
from ..export.library import library_to_json, write_library
from ..fileio import write_bytes_atomic, write_json_atomic, write_text_atomic
from ..kgts.build import build_kgts_data
from ..model import (
    DEFAULT_MODEL,
    ModelFile,
    build_skeleton,
    format_model_file,
    load_skeleton,
    parse_model_file,
)
from ..model.allometry import load_growth_table, morph_model
from ..motion.gaitfile import load_gait
from ..runinfo import write_run_json
from ..sim.kd import KdFile, load_kd
from .herd_manifest import HerdError, HerdMember, write_herd
from .kd import write_kd
from .sd import check_model, prediction_errors
from .study import scan_stage, sequential, write_model

# coat colours (linear RGB-ish albedo), darkening with age; fillies chestnut, colts bay
_COATS = {"filly": (0.62, 0.36, 0.18), "colt": (0.42, 0.26, 0.15), "adult": (0.3, 0.2, 0.14)}
#: the skinned body's coat (`body.mesh.COATS`) by sex, as the colours above
BODY_COATS = {"filly": "chestnut", "colt": "bay", "adult": "bay"}
#: meshing grid of a member's body (m at the warmblood's size): about 10k triangles a horse
#: (the game's single horse takes the 0.016 default, ~30k), for a herd seen from metres away
BODY_VOXEL = 0.045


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


    out.mkdir(parents=True, exist_ok=True)
    model_path, kd_path = out / f"{name}.horse", out / f"{name}.kd"
    motion_path = out / f"{name}.{gait}.gait"
    mf = replace(model, kd_file=kd_path.name, model=name.upper())
    write_kd(kd_path, kd, f"Spring-dampers for {name} ({label}), written by muybridge herd.")
    write_text_atomic(model_path, header + format_model_file(mf))
    if Path(motion).resolve() != motion_path.resolve():
        shutil.copyfile(motion, motion_path)
    sk = build_skeleton(mf)
    library = write_member_library(out, name, gait)
    usd_name = None
    if usd:
        usd_name = export_usd(out / f"{name}.usda", sk, motion_path, gait)
    body = export_body(out / f"{name}.glb", sk, motion_path, gait, sex)
    return HerdMember(name=name, label=label, age_weeks=age_weeks, sex=sex,
                      library=library.name, model=model_path.name, kd=kd_path.name,
                      motion=motion_path.name, usd=usd_name, body=body,
                      hip_height=sk.hip_height,
                      mass=sk.total_mass, count=count, colour=coat(sex, age_weeks),
                      optimisation=optimisation or {})


def _member_data(out: Path, name: str, gait: str) -> tuple[Any, Any]:

    model_path = out / f"{name}.horse"
    sk = load_skeleton(model_path)
    # the member's own motion plays as it was optimised: the evolved adjusters of
    # data/gaits/adjusters were fitted to the seed's kinematics, not to it
    data = build_kgts_data(skeleton=sk, model_path=model_path,
                           motion_files={gait: out / f"{name}.{gait}.gait"},
                           adjuster_files={gait: None})
    return data, sk


def member_library_json(out: Path, name: str, gait: str = "trot") -> dict[str, Any]:
    """The gait library of member `name` from its files in `out` (NAME.horse, NAME.GAIT.gait)
    as a JSON document: what `write_member_library` writes."""

    return library_to_json(*_member_data(out, name, gait))


def write_member_library(out: Path, name: str, gait: str = "trot") -> Path:
    """Write NAME.gaits.json beside the member's model and motion."""

    library = out / f"{name}.gaits.json"
    write_library(library, *_member_data(out, name, gait))
    return library


def export_body(path: Path, skeleton: Any, motion: Path, gait: str, sex: str,
                froude: float = 1.8) -> str:
    """The member's skinned body as glTF (`export gltf`'s body at BODY_VOXEL, one cycle of its
    motion as the clip), which the Godot herd scene draws every horse of the member with
    (scenes/herd_body.gd); reopened and checked."""
    clip = usd_export.gait_cycle_clip(skeleton, gait, load_gait(motion), froude=froude)
    body = build_body(skeleton, coat=BODY_COATS[sex], voxel=BODY_VOXEL)
    write_gltf(path, skeleton, body, [clip], fps=24.0)
    back = read_gltf(path)
    if back.names != [b.name for b in skeleton.bones]:
        raise HerdError("the body's joints are not the skeleton's bones", file=path)
    return path.name


def export_usd(path: Path, skeleton: Any, motion: Path, gait: str,
               froude: float = 1.8) -> str | None:
    """The member's USD stage: its skeleton and body with one cycle of its motion at `froude`
    (`muybridge.export.usd`, UsdSkel), reopened and checked."""
    clip = usd_export.gait_cycle_clip(skeleton, gait, load_gait(motion), froude=froude)
    usd_export.write_usd(path, skeleton, [clip],
                         comment=f"{skeleton.name}: {gait} optimised for this morphology "
                                 "(muybridge herd, thesis 9.2)")
    check = usd_export.check_usd(path)
    if not check.ok:

        raise HerdError(f"USD check failed: {'; '.join(check.errors)}", file=path)
    return path.name

def run_herd(out: Path, *, ages: list[float], sexes: list[str], settings: Any,
             base_gait: str | Path, count: int = 4, usd: bool = True,
             install: Path | None = None, progress: bool = True) -> dict[str, Any]:
    """Every (age, sex) model: the VMS model, the s-d scan, the sequential optimisation
    (s-d GE, then motion GE; `morph.study`), a stand/trot check, and its herd files; then
    herd.json. `install`: also copy the herd into that directory (the Godot project's)."""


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
    provenance = {"base_model": str(DEFAULT_MODEL.name),
                  "growth_table": "allometry_thoroughbred.toml (Table 9.1)",
                  "settings": settings.to_dict()}
    doc = write_herd(out / "herd.json", members, gait=settings.gait, froude=1.8,
                     provenance=provenance)
    write_json_atomic(out / "checks.json", checks)
    herd_report(out)
    herd_stage = write_herd_usd(out / "herd.usda", members) if usd else None
    if install is not None:
        install.mkdir(parents=True, exist_ok=True)
        for p in install.iterdir():
            if p.is_file():
                p.unlink()
        for m in members:
            for f in (m.model, m.kd, m.motion, m.body):  # Godot reads no USD
                if f:
                    shutil.copyfile(out / f, install / f)
            # rebuilt there, so that its provenance names the installed files
            write_member_library(install, m.name, settings.gait)
        write_herd(install / "herd.json", [replace(m, usd=None) for m in members],
                   gait=settings.gait, froude=1.8, provenance=provenance)
    return {"out": str(out), "manifest": str(out / "herd.json"), "report": str(out / "report.md"),
            "usd": str(herd_stage) if herd_stage else None,
            "members": doc["members"],
            "horses": sum(m.count for m in members), "installed": str(install) if install
            else None}


def herd_report(out: Path) -> str:
    """report.md of a herd directory from its herd.json and checks.json: per morphology its
    hip height against Table 9.1, the optimisation's scores and the verification run (stands,
    trots validly, duty factor and stride errors against the dynamic-similarity predictions)."""


    doc = json.loads((out / "herd.json").read_text(encoding="utf-8"))
    checks = json.loads((out / "checks.json").read_text(encoding="utf-8"))
    settings = doc.get("provenance", {}).get("settings", {})

    def pct(x: float | None) -> str:
        return "n/a" if x is None or not math.isfinite(x) else f"{100 * x:+.0f} %"

    lines = ["# Herd (thesis §9.2.5): per-morphology optimisation and verification", "",
             f"Sequential approach per model: s-d scan, s-d GE ({settings.get('sd_generations')}"
             f" generations), motion GE ({settings.get('motion_generations')} generations), "
             f"population {settings.get('population')}, seed {settings.get('seed')}; "
             f"{settings.get('gait')} at Fr {settings.get('froude')}. Verification: a fresh "
             "physics run (MuJoCo) of the best motion with the optimised coefficients, "
             f"{max(6, settings.get('cycles') or 0)} measured cycles; errors are (measured - "
             "predicted) / predicted. Fitness: lower is better, 10000 = invalid.", "",
             "| model | hip (m) | Table 9.1 (m) | mass (kg) | scan scale | s-d best | "
             "motion best | stands | trots validly | in range | fitness | duty fore | "
             "duty hind | stride fore | stride hind |",
             "|" + "---|" * 15]
    for m in doc["members"]:
        o, c = m["optimisation"], checks.get(m["name"])
        if not c:
            continue
        e = prediction_errors(c)
        lines.append(
            f"| {m['label']} | {m['hip_height']:.3f} | {o['hip_height_predicted']:.3f} | "
            f"{m['mass']:.0f} | {o['scan_scale']:g} | {o['sd_score']:.1f} | "
            f"{o['motion_score']:.1f} | {c['stands']} | {c['trots']} | {c['in_range']} | "
            f"{c['fitness']:.1f} | {pct(e['duty_fore_error'])} | {pct(e['duty_hind_error'])} | "
            f"{pct(e['stride_fore_error'])} | {pct(e['stride_hind_error'])} |")
    horses = sum(m["count"] for m in doc["members"])
    lines += ["", f"{horses} horses of {len(doc['members'])} morphologies in herd.json "
              f"(the Godot herd scene plays them at Fr {doc['froude']:g})."]
    text = "\n".join(lines) + "\n"
    write_text_atomic(out / "report.md", text)
    return text


ROW_SPACING = 1.6  # m between the morphologies' rows (y), as the Godot herd scene lays them out
HORSE_SPACING = 3.2  # m between horses in a row (x)


def write_herd_usd(path: Path, members: list[HerdMember]) -> Path | None:
    """herd.usda: an assembly with each member's own stage as a payload `count` times, one row per
    morphology, horses one behind another, reopened and checked (`export.usd.check_usd` on the
    composed stage). None when a member has no USD stage or this checkout has no exporter."""
    if not members or any(m.usd is None for m in members):
        return None
    from pxr import Gf, Kind, Sdf, Usd, UsdGeom


    layer = Sdf.Layer.CreateAnonymous(".usda")
    # the members are payloads (a DCC loads them on demand); nothing is loaded while writing,
    # as the anonymous layer cannot resolve the relative paths
    stage = Usd.Stage.Open(layer, Usd.Stage.LoadNone)
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, UsdGeom.LinearUnits.meters)
    root = UsdGeom.Xform.Define(stage, "/Herd")
    stage.SetDefaultPrim(root.GetPrim())
    Usd.ModelAPI(root.GetPrim()).SetKind(Kind.Tokens.assembly)
    fps, end = None, 0.0
    for row, m in enumerate(members):
        member = Usd.Stage.Open(str(path.parent / m.usd))
        fps = fps or member.GetTimeCodesPerSecond()
        end = max(end, member.GetEndTimeCode())
        group = UsdGeom.Xform.Define(stage, f"/Herd/{m.name}")
        Usd.ModelAPI(group.GetPrim()).SetKind(Kind.Tokens.group)
        group.GetPrim().SetCustomData({"label": m.label, "hip_height": m.hip_height,
                                       "mass": m.mass, "sex": m.sex,
                                       "age_weeks": m.age_weeks if m.age_weeks else 0.0})
        for k in range(m.count):
            # typeless: the payload's SkelRoot gives the prim its type
            prim = stage.DefinePrim(f"/Herd/{m.name}/horse_{k}")
            prim.GetPayloads().AddPayload(f"./{m.usd}")
            UsdGeom.Xformable(prim).AddTranslateOp().Set(Gf.Vec3d(-k * HORSE_SPACING,
                                                (row - (len(members) - 1) / 2) * ROW_SPACING,
                                                0.0))
    stage.SetTimeCodesPerSecond(fps or 60.0)
    stage.SetFramesPerSecond(fps or 60.0)
    stage.SetStartTimeCode(0.0)
    stage.SetEndTimeCode(end)
    layer.documentation = (f"Muybridge herd: {sum(m.count for m in members)} horses of "
                           f"{len(members)} morphologies (muybridge herd, thesis 9.2.5)")
    write_bytes_atomic(path, layer.ExportToString().encode("utf-8"))
    check = usd_export.check_usd(path)
    if not check.ok:
        raise HerdError(f"USD check failed: {'; '.join(check.errors)}", file=path)
    return path
