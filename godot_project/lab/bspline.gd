## The periodic uniform cubic B-spline through N data points at phases i/N (thesis §7.2.2, the
## MDDE's interpolation; the same curve as optimizer/muybridge/motion/discrete.py, which drives
## the physics). Interpolation asks for coefficients c with (c[i-1] + 4 c[i] + c[i+1]) / 6 =
## y[i], indices modulo N: a strictly diagonally dominant circulant system, so Gauss-Seidel
## converges (the error shrinks by at least half per sweep); 60 sweeps reach rounding.
extends RefCounted

const SWEEPS := 60


static func coefficients(y: PackedFloat64Array) -> PackedFloat64Array:
	var n := y.size()
	var c := y.duplicate()
	for sweep in SWEEPS:
		var change := 0.0
		for i in n:
			var v := (6.0 * y[i] - c[posmod(i - 1, n)] - c[(i + 1) % n]) / 4.0
			change = maxf(change, absf(v - c[i]))
			c[i] = v
		if change < 1e-12:
			break
	return c


## The spline at `phase` (taken modulo 1) from its coefficients.
static func evaluate(c: PackedFloat64Array, phase: float) -> float:
	var n := c.size()
	var x := fposmod(phase, 1.0) * n
	var i := mini(int(floor(x)), n - 1)
	var u := x - i
	var u2 := u * u
	var u3 := u2 * u
	return (c[posmod(i - 1, n)] * (1.0 - u) * (1.0 - u) * (1.0 - u)
		+ c[i] * (3.0 * u3 - 6.0 * u2 + 4.0)
		+ c[(i + 1) % n] * (-3.0 * u3 + 3.0 * u2 + 3.0 * u + 1.0)
		+ c[(i + 2) % n] * u3) / 6.0


## `samples` values of the spline through `points` at phases k / samples (the thesis's 100).
static func sample(points: Array, samples: int = 100) -> PackedFloat64Array:
	var c := coefficients(PackedFloat64Array(points))
	var out := PackedFloat64Array()
	out.resize(samples)
	for k in samples:
		out[k] = evaluate(c, float(k) / samples)
	return out
