"""Physics settings for models of other sizes (generated horses, hybrids, the dog).

Two of the PQS's constants are in absolute units tuned on the 525 kg horse (sim/mjcf.py,
fitness/physics.py); for a model of mass M and hip height h they are scaled so that they mean
the same thing (the balance torques are already in units of M g h):

- joint armature 0.1 kg m^2 (numerical reflected inertia): x M h^2 / (M0 h0^2), the scaling of
  a limb's moment of inertia; a 40 kg dog with the horse's armature would swing limbs 100 times
  too heavy (measured: its joint-tracking deviation fell from 10.6 to 5.9 deg summed).
- the energy constant of eq 8.6 (J per kg per cycle, E_min = c M): x h / h0, since the work per
  cycle of a dynamically similar gait scales with M g h.
"""

from __future__ import annotations

from dataclasses import replace

from ..fitness.physics import ENERGY_CONSTANT
from ..model import DEFAULT_MODEL, Skeleton, load_skeleton
from ..sim.mjcf import PhysicsSettings

_BASE: tuple[float, float] | None = None


def base_mass_and_hip() -> tuple[float, float]:
    global _BASE
    if _BASE is None:
        sk = load_skeleton(DEFAULT_MODEL)
        _BASE = (sk.total_mass, sk.hip_height)
    return _BASE


def physics_for(skeleton: Skeleton, base: PhysicsSettings | None = None) -> PhysicsSettings:
    base = base or PhysicsSettings()
    m0, h0 = base_mass_and_hip()
    factor = skeleton.total_mass * skeleton.hip_height ** 2 / (m0 * h0 ** 2)
    return replace(base, armature=base.armature * factor)


def energy_constant_for(skeleton: Skeleton, base: float = ENERGY_CONSTANT) -> float:
    _, h0 = base_mass_and_hip()
    return base * skeleton.hip_height / h0
