## One of the MDDE's limb visualisations (thesis §7.2.3, Fig 7.9) for the selected limb, against
## its cycle phase: the present cycle bright, the one before dim (as the CMA keeps the last
## cycle's box, §7.1.2), so the effect of an edit shows against the motion before it.
##   reach:   the hoof sole ahead of (+) or behind the shoulder / hip joint (m)
##   lateral: the sole to the left (+) or right of that joint (m)
##   lift:    the sole's height above the ground (m): skipping hooves show as bumps in stance
## Positions are taken in the horse's heading frame, so a turn does not tilt the plots.
extends "res://lab/plot_canvas.gd"

const Coords := preload("res://lab/lab_coords.gd")
const TITLES := {"reach": "Limb reach: hoof ahead of joint", "lateral": "Lateral: hoof left of joint",
	"lift": "Hoof lift: sole height"}

var mode := "reach"


func _ready() -> void:
	custom_minimum_size = Vector2(240, 110)


func value(frame: Dictionary, l: int) -> float:
	var sole: Array = frame.hooves[l]
	if mode == "lift":
		return float(sole[2])
	var joint: Array = frame.bones[model.girdle[l]]
	var rel: Vector3 = Coords.in_heading_frame(sole, joint, float(frame.heading))
	return rel.x if mode == "reach" else rel.y


func _draw() -> void:
	var l: int = model.LIMBS.find(limb) if model != null else -1
	if l < 0 or history == null or history.is_empty():
		draw_frame(TITLES[mode])
		return
	var period := 1.0 / maxf(float(state.get("stride_frequency", 1.0)), 0.05)
	var frames: Array = history.window(2.0 * period)
	var split := history.now() - period
	var older := frames.filter(func(f: Dictionary) -> bool: return float(f.t) < split)
	var recent := frames.filter(func(f: Dictionary) -> bool: return float(f.t) >= split)
	var values := PackedFloat64Array()
	for f in frames:
		values.append(value(f, l))
	var r := value_range(values, 0.1 if mode != "lateral" else 0.06)
	var now_value := value(history.latest(), l)
	var rect := draw_frame("%s %s" % [limb, TITLES[mode]], "%+.2f m" % now_value)
	draw_axes(rect, r.x, r.y, "")
	var fn := func(f: Dictionary) -> float: return value(f, l)
	draw_phase_line(rect, older, l, fn, r.x, r.y, Color(ACTUAL, 0.3), 1.5)
	draw_phase_line(rect, recent, l, fn, r.x, r.y, Color(0.95, 0.85, 0.4), 2.0)
	draw_indicator(rect, phase_of(history.latest(), l))
