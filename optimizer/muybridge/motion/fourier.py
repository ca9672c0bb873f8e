"""Fourier decomposition of one cycle of samples into a sum of sinusoids (thesis §6.2.1).

For N samples y_i at phases i/N the discrete Fourier series is exact:
    y(t) = c_0 + sum_{k=1}^{N/2} a_k sin(k*2*PI*t + phi_k)
The thesis keeps the "most influential" terms: those with amplitude >= `threshold` within a
harmonic range (§8.2.1: threshold 1 degree, harmonics 1-8). The offset c_0 is always kept.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .sinusoids import Sinusoid, SumOfSinusoids


@dataclass(frozen=True, slots=True)
class Spectrum:
    """offset, and per harmonic k = 1..N//2 the amplitude and phase of a_k sin(k 2 pi t + phi)."""

    offset: float
    amplitudes: np.ndarray  # index k-1
    phases: np.ndarray

    def as_sinusoids(self) -> SumOfSinusoids:
        return SumOfSinusoids(self.offset, tuple(
            Sinusoid(float(a), k, float(p))
            for k, (a, p) in enumerate(zip(self.amplitudes, self.phases, strict=True), start=1)
            if a > 0))


def spectrum(samples: ArrayLike) -> Spectrum:
    y = np.asarray(samples, dtype=np.float64)
    if y.ndim != 1 or y.size < 2:
        raise ValueError("need a 1-D array of at least 2 samples")
    n = y.size
    spec = np.fft.rfft(y)
    offset = float(spec[0].real / n)
    coeffs = spec[1:]
    # X_k = sum y_i exp(-2 pi i k i/N): y has  (2/N)(Re X_k cos - Im X_k sin)  at harmonic k
    cos_c = 2.0 * coeffs.real / n
    sin_c = -2.0 * coeffs.imag / n
    if n % 2 == 0:  # the Nyquist harmonic is not doubled and has no sine part
        cos_c[-1] = coeffs[-1].real / n
        sin_c[-1] = 0.0
    # s sin(x) + c cos(x) = A sin(x + phi) with A = hypot(s, c), phi = atan2(c, s)
    return Spectrum(offset, np.hypot(sin_c, cos_c), np.arctan2(cos_c, sin_c))


def fourier_fit(
    samples: ArrayLike,
    *,
    threshold: float = 1.0,
    harmonics: tuple[int, int] = (1, 8),
) -> SumOfSinusoids:
    """The sum of sinusoids of `samples` (one cycle, uniform phases), keeping terms with
    amplitude >= `threshold` and harmonic in [harmonics[0], harmonics[1]]."""
    lo, hi = harmonics
    if lo < 1 or hi < lo:
        raise ValueError(f"harmonic range must be 1 <= lo <= hi, got {harmonics}")
    if not (threshold >= 0 and math.isfinite(threshold)):
        raise ValueError(f"threshold must be >= 0, got {threshold}")
    spec = spectrum(samples)
    terms = tuple(
        Sinusoid(float(spec.amplitudes[k - 1]), k, float(spec.phases[k - 1]))
        for k in range(lo, min(hi, spec.amplitudes.size) + 1)
        if spec.amplitudes[k - 1] >= threshold and spec.amplitudes[k - 1] > 0
    )
    return SumOfSinusoids(spec.offset, terms)


def fit_sinusoids(curve: Any, *, samples: int = 256, harmonics: tuple[int, int] = (1, 12),
                  threshold: float = 0.25, decimals: int = 4) -> SumOfSinusoids:
    """The sum of sinusoids nearest a periodic curve (any object with `evaluate(phase)`):
    sampled at `samples` uniform phases, `fourier_fit`, amplitudes and phases rounded to
    `decimals` (what a gait file or a grammar alternative carries). The defaults are the
    project's seed setting (data/seed/trot.toml: harmonics 1-12, 0.25 degrees)."""
    t = np.arange(samples) / samples
    fit = fourier_fit(curve.evaluate(t), threshold=threshold, harmonics=harmonics)
    return SumOfSinusoids(round(fit.offset, decimals), tuple(
        Sinusoid(round(x.amplitude, decimals), x.harmonic, round(x.phase, decimals))
        for x in fit.terms))
