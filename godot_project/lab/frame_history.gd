## The last SECONDS of streamed frames (simulation time), shared by every plot: the motion
## curve's last cycle, the limb plots, the footfall and stick diagrams, and the tests.
## Frames are kept as the parsed messages; a reset (time going back) starts the history again.
extends RefCounted

const SECONDS := 8.0

var frames: Array = []


func clear() -> void:
	frames.clear()


func add(frame: Dictionary) -> void:
	if not frames.is_empty() and float(frame.t) < float(frames[-1].t):
		frames.clear()  # the horse was reset
	frames.append(frame)
	var oldest := float(frame.t) - SECONDS
	var drop := 0
	while drop < frames.size() - 1 and float(frames[drop].t) < oldest:
		drop += 1
	if drop > 0:
		frames = frames.slice(drop)


func is_empty() -> bool:
	return frames.is_empty()


func latest() -> Dictionary:
	return frames[-1] if not frames.is_empty() else {}


func now() -> float:
	return float(frames[-1].t) if not frames.is_empty() else 0.0


## The frames of the last `seconds`.
func window(seconds: float) -> Array:
	var t0 := now() - seconds
	var i := frames.size()
	while i > 0 and float(frames[i - 1].t) >= t0:
		i -= 1
	return frames.slice(i)


## Indices (into `frames`) where `limb`'s phase wrapped to a new cycle, oldest first.
func cycle_starts(limb: int) -> PackedInt32Array:
	var out := PackedInt32Array()
	for i in range(1, frames.size()):
		var a := float(frames[i - 1].phase[limb])
		var b := float(frames[i].phase[limb])
		if a >= 0.0 and b >= 0.0 and b < a - 0.5:
			out.append(i)
	return out


## The frames of `limb`'s last completed cycle (from one wrap to the next), [] if none yet.
func last_cycle(limb: int, back: int = 0) -> Array:
	var starts := cycle_starts(limb)
	if starts.size() < 2 + back:
		return []
	var end := starts[starts.size() - 1 - back]
	return frames.slice(starts[starts.size() - 2 - back], end)
