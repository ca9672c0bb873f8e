## The CMA's hoof visualisations (thesis §7.1.2, Fig 7.4) of the selected limb, from the
## `horse: "cma"` frames (the trunk held still, so the hoof's path is bounded): the fading trail
## of the sole (the last TRAIL_CYCLES cycles) and the per-cycle bounding box: `current` expands
## as the hoof moves; when the limb's phase wraps to a new cycle it becomes `last` (drawn black,
## static) and a new current box starts. Points are model coordinates [x forward, y left, z up].
extends RefCounted

const TRAIL_CYCLES := 1.5

var limb := -1  ## 0..3
var trail: Array = []  ## [[t, Vector3, phase]] oldest first
var current := AABB()
var last := AABB()
var has_current := false
var has_last := false
var cycles := 0  ## cycle starts seen since the last clear
var _last_phase := -1.0
var _last_t := -1.0


func clear() -> void:
	trail.clear()
	has_current = false
	has_last = false
	cycles = 0
	_last_phase = -1.0
	_last_t = -1.0


## Adds one frame; `period` is the stride period (s), for the length of the trail.
func add(frame: Dictionary, l: int, period: float) -> void:
	if l != limb:
		clear()
		limb = l
	var t := float(frame.t)
	if t < _last_t:  # CMA mode started again: its clock too
		clear()
	_last_t = t
	var s: Array = frame.hooves[l]
	var p := Vector3(float(s[0]), float(s[1]), float(s[2]))
	var phase := float(frame.phase[l])
	if _last_phase >= 0.0 and phase < _last_phase - 0.5:  # a new cycle
		if has_current:
			last = current
			has_last = true
		has_current = false
		cycles += 1
	_last_phase = phase
	if has_current:
		current = current.expand(p)
	else:
		current = AABB(p, Vector3.ZERO)
		has_current = true
	trail.append([t, p, phase])
	var oldest := t - TRAIL_CYCLES * period
	var drop := 0
	while drop < trail.size() - 1 and float(trail[drop][0]) < oldest:
		drop += 1
	if drop > 0:
		trail = trail.slice(drop)


## 0 (oldest kept) .. 1 (now): how bright a trail point is.
func freshness(i: int) -> float:
	if trail.size() < 2:
		return 1.0
	var t0 := float(trail[0][0])
	var t1 := float(trail[-1][0])
	return (float(trail[i][0]) - t0) / maxf(t1 - t0, 1e-6)
