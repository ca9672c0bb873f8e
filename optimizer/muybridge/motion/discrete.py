"""Discrete motion data and its periodic cubic B-spline interpolation (thesis §6.2, §7.2.2).

A `DiscreteCurve` holds N values sampled at phases i/N, i = 0..N-1 (the MDDE's 20 values per
bone, App. B.3.1). It reads between samples with the periodic cubic B-spline that interpolates
them (so the curve passes through every sample, is C2 and wraps smoothly from phase 1 back
to 0); `resample(100)` gives the thesis's 100 values per cycle.

The spline is a uniform cubic B-spline with one knot per sample. Interpolation asks for
coefficients c with (c[i-1] + 4 c[i] + c[i+1]) / 6 = y[i] (indices modulo N): a circulant
system, solved exactly with one FFT (its eigenvalues (4 + 2 cos(2 pi j/N)) / 6 never vanish).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike


class PeriodicBSpline:
    """The periodic uniform cubic B-spline through `values` at phases i/N (period 1)."""

    def __init__(self, values: ArrayLike) -> None:
        y = np.asarray(values, dtype=np.float64)
        if y.ndim != 1 or y.size < 4:
            raise ValueError("need a 1-D array of at least 4 samples for a periodic cubic "
                             "spline")
        if not np.isfinite(y).all():
            raise ValueError("samples must be finite")
        n = y.size
        kernel = np.zeros(n)
        kernel[0], kernel[1], kernel[-1] = 4 / 6, 1 / 6, 1 / 6
        self.n = n
        self.coefficients = np.fft.irfft(np.fft.rfft(y) / np.fft.rfft(kernel), n)

    def __call__(self, phase: ArrayLike, derivative: int = 0) -> np.ndarray:
        """Value (or its 1st / 2nd derivative by phase) at `phase`, taken modulo 1."""
        t = np.mod(np.asarray(phase, dtype=np.float64), 1.0)
        n, c = self.n, self.coefficients
        x = t * n
        i = np.minimum(np.floor(x).astype(np.int64), n - 1)
        u = x - i
        c0, c1, c2, c3 = c[(i - 1) % n], c[i], c[(i + 1) % n], c[(i + 2) % n]
        if derivative == 0:
            w = ((1 - u) ** 3 / 6, (3 * u**3 - 6 * u**2 + 4) / 6,
                 (-3 * u**3 + 3 * u**2 + 3 * u + 1) / 6, u**3 / 6)
            scale = 1.0
        elif derivative == 1:
            w = (-((1 - u) ** 2) / 2, (3 * u**2 - 4 * u) / 2, (-3 * u**2 + 2 * u + 1) / 2,
                 u**2 / 2)
            scale = float(n)
        elif derivative == 2:
            w = (1 - u, 3 * u - 2, 1 - 3 * u, u)
            scale = float(n * n)
        else:
            raise ValueError("derivative must be 0, 1 or 2")
        return scale * (c0 * w[0] + c1 * w[1] + c2 * w[2] + c3 * w[3])


def periodic_bspline(values: ArrayLike) -> PeriodicBSpline:
    """The periodic cubic B-spline through `values` at phases i/N (period 1)."""
    return PeriodicBSpline(values)


@dataclass(frozen=True)
class DiscreteCurve:
    """N samples of one cycle at phases i/N, read through a periodic cubic B-spline."""

    values: np.ndarray
    _spline: PeriodicBSpline = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        values = np.array(self.values, dtype=np.float64)
        values.setflags(write=False)
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "_spline", periodic_bspline(values))

    @property
    def phases(self) -> np.ndarray:
        return np.arange(self.values.size) / self.values.size

    def evaluate(self, phase: ArrayLike) -> np.ndarray:
        """B-spline values at `phase` (taken modulo 1)."""
        return self._spline(phase)

    def derivative(self, phase: ArrayLike) -> np.ndarray:
        """d value / d phase."""
        return self._spline(phase, 1)

    def to_text(self) -> str:
        """The gait file's DISC line: the values, shortest round-trip form."""
        return " ".join(repr(float(v)) for v in self.values)

    @classmethod
    def parse(cls, text: str) -> DiscreteCurve:
        """A DISC line: whitespace-separated numbers (ValueError names the bad one)."""
        values = []
        for word in text.split():
            try:
                values.append(float(word))
            except ValueError:
                raise ValueError(f"not a number: {word!r}") from None
        return cls(np.asarray(values))

    def resample(self, n: int) -> DiscreteCurve:
        """n values at phases j/n read off the B-spline (thesis: 20 -> 100)."""
        return DiscreteCurve(self.evaluate(np.arange(n) / n))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, DiscreteCurve) and np.array_equal(self.values, other.values)

    __hash__ = None  # type: ignore[assignment]
