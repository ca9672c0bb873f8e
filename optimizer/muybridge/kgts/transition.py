"""Transitional curves (thesis §10.3.1, §6.2.2, Fig. 6.8).

For one curve slot, from gait A at Froude number Fr_A to gait B at Fr_B (both adjusted: gait
curve + adjuster), with N = `samples` (100):

1. a_j = A(t_j), b_j = B(t_j) at t_j = j / N, j = 0 .. N-1.
2. offsets (the waveforms' means): off_A = (sum_j a_j) / N, summed in j order from 0.0;
   likewise off_B.
3. the average zero-offset waveform: w_j = 0.5 * ((a_j - off_A) + (b_j - off_B)) for
   j < N, and w_N = w_0 (the waveforms are periodic).
4. joins (Fig. 6.8): start = A(1.0), the stored last value of the current gait's cycle;
   end = B(0.0), the first value of the next gait's. Offset ramp r(u) = R0 + (R1 - R0) * u with
   R0 = start - w_0, R1 = end - w_N, so the curve starts and ends exactly on the joins.
5. features (§6.2.2 conversion): for j = 1 .. N-1, with d- = w_j - w_(j-1) and
   d+ = w_j - w_(j+1), sample j is a maximum when d- > EPS and d+ >= -EPS, a minimum when
   d- < -EPS and d+ <= EPS, with EPS = 1e-9 degrees: differences below it count as equal, so
   rounding noise (two waveforms that cancel) makes no features and a flat top gives one
   feature at its first sample.
   Each gives a feature at position u_j = j / N with value v_j = w_j + r(u_j); the curve is
   ``START start``, the features in order, then a last feature ``end`` at position 1, ``END``.
   A feature is written MAX when its value is >= the previous feature's value, else MIN (so
   the §6.2.2 constraints hold even where the ramp tilts an extremum).
6. evaluation: `muybridge.motion.piecewise.PiecewiseCurve.evaluate` (eq 6.1 segments) at the
   limb's progress u in [0, 1] through its stretched transition cycle.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..motion.piecewise import PiecewiseCurve, Segment

#: differences between neighbouring samples below this (degrees) count as equal
EPS = 1e-9
#: phases (any shape) -> slot values (shape + (n_slots,)), degrees
SlotFn = Callable[[np.ndarray], np.ndarray]


def sequential_mean(values: np.ndarray) -> float:
    """Sum in index order from 0.0, divided by the count (the rule the Rust port repeats;
    numpy's pairwise sum rounds differently)."""
    acc = 0.0
    for v in values.tolist():
        acc += v
    return acc / len(values)


def transition_curve(a: np.ndarray, b: np.ndarray, start: float, end: float) -> PiecewiseCurve:
    """The transitional curve of one slot from samples a_j, b_j (j = 0 .. N-1) of the two
    adjusted curves and the join values (module doc, steps 2-5)."""
    n = len(a)
    if n < 3 or len(b) != n:
        raise ValueError("need at least 3 samples of each curve, the same number")
    off_a, off_b = sequential_mean(a), sequential_mean(b)
    w = [0.5 * ((float(x) - off_a) + (float(y) - off_b)) for x, y in zip(a, b, strict=True)]
    w.append(w[0])
    r0, r1 = start - w[0], end - w[n]
    segments = []
    prev = start
    for j in range(1, n):
        before, after = w[j] - w[j - 1], w[j] - w[j + 1]
        if (before > EPS and after >= -EPS) or (before < -EPS and after <= EPS):
            here = w[j]
            u = j / n
            value = here + (r0 + (r1 - r0) * u)
            segments.append(Segment("MAX" if value >= prev else "MIN", value, u))
            prev = value
    segments.append(Segment("MAX" if end >= prev else "MIN", end, 1.0))
    return PiecewiseCurve(start, tuple(segments))


def transition_curves(curve_a: Callable[[np.ndarray], np.ndarray],
                      curve_b: Callable[[np.ndarray], np.ndarray],
                      samples: int = 100) -> list[PiecewiseCurve]:
    """Every slot's transitional curve; `curve_a`/`curve_b` map phases (k,) to slot values
    (k, n_slots) for the adjusted gaits A (at Fr_A) and B (at Fr_B)."""
    t = np.arange(samples, dtype=np.float64) / samples
    a = np.asarray(curve_a(t), dtype=np.float64)
    b = np.asarray(curve_b(t), dtype=np.float64)
    a_end = np.asarray(curve_a(np.array([1.0])), dtype=np.float64)[0]
    b_start = np.asarray(curve_b(np.array([0.0])), dtype=np.float64)[0]
    return [transition_curve(a[:, s], b[:, s], float(a_end[s]), float(b_start[s]))
            for s in range(a.shape[1])]
