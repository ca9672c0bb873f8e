"""Transition cycle stages per limb (thesis §10.3.1, Table 10.1).

TP = target phase - current phase, in percent of a cycle (Table B.3 offsets). With S = 100
stages per standard cycle::

    |TP| <  50:  stages = 100 + TP
    |TP| >= 50:  x = 100 - |TP|;  stages = 100 - x if TP > 0,  100 + x if TP < 0

so stages is in [50, 150] and stages = TP (mod 100): a limb that starts its transition cycle
at its own cycle start, runs `stages` stages and then starts the new gait at phase 0 lands on
the new offset (it started at p + 100 k and ends at p + 100 k + stages = q + 100 k').
"""

from __future__ import annotations

from collections.abc import Mapping

LIMBS = ("FL", "FR", "HL", "HR")
STAGES_PER_CYCLE = 100.0


def transition_stages(current: float, target: float, per_cycle: float = STAGES_PER_CYCLE
                      ) -> float:
    """Stages of one limb's transition cycle from offset `current` to `target` (percent)."""
    tp = target - current
    half = per_cycle / 2
    if abs(tp) < half:
        return per_cycle + tp
    x = per_cycle - abs(tp)
    return per_cycle - x if tp > 0 else per_cycle + x


def stage_table(current: Mapping[str, float], target: Mapping[str, float],
                per_cycle: float = STAGES_PER_CYCLE) -> dict[str, float]:
    """`transition_stages` for every limb (FL FR HL HR)."""
    return {limb: transition_stages(current[limb], target[limb], per_cycle) for limb in LIMBS}
