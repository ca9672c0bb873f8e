## One piecewise motion curve (thesis §6.2.2; optimizer/muybridge/motion/piecewise.py), as the
## CMA mode edits it (§7.1.1):
##   START v  MAX v p | MIN v p | WAVE v p | PLATEAU v p0 p1 ...  END
## Each segment starts at the previous value and position and eases to its own,
##   y = y0 + (y1 - y0) * (sin(u*PI - PI/2) + 1) / 2,   u in [0, 1] over the segment (eq 6.1);
## a PLATEAU is a WAVE to v at p0, then flat to p1. Before 0 the START value, after the last
## position the last value. MAX must not fall below the previous value, MIN not rise above it,
## positions increase and stay <= 1 (the server checks the same and names the column of a
## violation; this side keeps edits inside them so that a person rarely meets one).
##
## The features a person selects are the knots: START (value only), one per MAX/MIN/WAVE, two
## per PLATEAU (its start, whose value is the plateau's, and its end).
extends RefCounted

const KINDS: PackedStringArray = ["MAX", "MIN", "WAVE", "PLATEAU"]
const MIN_GAP := 0.01  ## the smallest step between two positions (they are written with 2 decimals)

var start := 0.0
## [{kind, value, position, end (PLATEAU only, else -1)}]
var segments: Array = []


## Reads the string form; returns the curve, or a String saying what is wrong (the server's
## message is the one shown to a person; this one only guards the plot).
static func parse(text: String) -> Variant:
	var toks := normalised(text).split(" ", false)
	var out = load("res://lab/piecewise.gd").new()
	if toks.size() < 3 or toks[0] != "START" or not toks[1].is_valid_float():
		return "expected START value ..."
	out.start = toks[1].to_float()
	var i := 2
	while i < toks.size():
		var kw := toks[i]
		if kw == "END":
			return out if i == toks.size() - 1 else "text after END"
		if not kw in KINDS:
			return "unknown segment type %s" % kw
		var n := 3 if kw == "PLATEAU" else 2
		if i + n >= toks.size():
			return "%s: missing numbers" % kw
		for k in n:
			if not toks[i + 1 + k].is_valid_float():
				return "%s: expected a number, found %s" % [kw, toks[i + 1 + k]]
		out.segments.append({"kind": kw, "value": toks[i + 1].to_float(),
			"position": toks[i + 2].to_float(), "end": toks[i + 3].to_float() if n == 3 else -1.0})
		i += 1 + n
	return "missing END"


## Whitespace of any kind (a person's line breaks) as single spaces.
static func normalised(text: String) -> String:
	var re := RegEx.create_from_string("\\s+")
	return re.sub(text, " ", true).strip_edges()


func duplicate_curve() -> RefCounted:
	var c = load("res://lab/piecewise.gd").new()
	c.start = start
	for s in segments:
		c.segments.append(s.duplicate())
	return c


## The string form, numbers with up to 2 decimals (what the server reads back).
func to_text() -> String:
	var parts := PackedStringArray(["START", num(start)])
	for s in segments:
		parts.append(s.kind)
		parts.append(num(s.value))
		parts.append(num(s.position))
		if s.kind == "PLATEAU":
			parts.append(num(s.end))
	parts.append("END")
	return " ".join(parts)


## Where a feature's keyword and numbers lie in to_text(): Vector2i(first, past the last)
## character (the panel highlights them in the string).
func feature_span(f: Dictionary) -> Vector2i:
	var at := 0
	var words := PackedStringArray(["START", num(start)])
	if f.segment < 0:
		return Vector2i(0, " ".join(words).length())
	at = " ".join(words).length() + 1
	for i in segments.size():
		var s: Dictionary = segments[i]
		var w := PackedStringArray([s.kind, num(s.value), num(s.position)])
		if s.kind == "PLATEAU":
			w.append(num(s.end))
		var piece := " ".join(w)
		if i == f.segment:
			return Vector2i(at, at + piece.length())
		at += piece.length() + 1
	return Vector2i(0, 0)


## Up to 2 decimals, no trailing zeros, never "-0".
static func num(v: float) -> String:
	var t := ("%.2f" % v).rstrip("0").rstrip(".")
	return "0" if t == "-0" or t == "" else t


## (positions, values) the eased segments run between, as the Python side's `knots`.
func knots() -> Array:
	var xs := PackedFloat64Array([0.0])
	var ys := PackedFloat64Array([start])
	for s in segments:
		if s.kind == "PLATEAU":
			if s.position > xs[-1]:
				xs.append(s.position)
				ys.append(s.value)
			xs.append(s.end)
			ys.append(s.value)
		else:
			xs.append(s.position)
			ys.append(s.value)
	return [xs, ys]


func evaluate(t: float) -> float:
	var k := knots()
	return evaluate_knots(k[0], k[1], t)


static func evaluate_knots(xs: PackedFloat64Array, ys: PackedFloat64Array, t: float) -> float:
	if xs.size() < 2:
		return ys[0]
	var i := xs.size() - 2
	while i > 0 and xs[i] > t:
		i -= 1
	var span := xs[i + 1] - xs[i]
	var u := clampf((t - xs[i]) / span, 0.0, 1.0) if span > 0.0 else 1.0
	return ys[i] + (ys[i + 1] - ys[i]) * (sin(u * PI - PI / 2.0) + 1.0) / 2.0


## `n` + 1 values at phases k / n, k = 0..n.
func sample(n: int = 100) -> PackedFloat64Array:
	var k := knots()
	var out := PackedFloat64Array()
	for j in n + 1:
		out.append(evaluate_knots(k[0], k[1], float(j) / n))
	return out


# ---- features ----------------------------------------------------------------------------

## The selectable knots: [{segment (-1: START), plateau_end (bool), label}] in phase order.
func features() -> Array:
	var out := [{"segment": -1, "plateau_end": false}]
	for i in segments.size():
		out.append({"segment": i, "plateau_end": false})
		if segments[i].kind == "PLATEAU":
			out.append({"segment": i, "plateau_end": true})
	return out


## A feature's (phase, value).
func feature_point(f: Dictionary) -> Vector2:
	if f.segment < 0:
		return Vector2(0.0, start)
	var s: Dictionary = segments[f.segment]
	return Vector2(s.end if f.plateau_end else s.position, s.value)


## What a feature is, for the panels: "START 3.5", "MAX 48.01 at 0.77", "PLATEAU end at 0.6".
func feature_text(f: Dictionary) -> String:
	if f.segment < 0:
		return "START %s" % num(start)
	var s: Dictionary = segments[f.segment]
	if s.kind == "PLATEAU":
		return "PLATEAU %s from %s to %s (%s)" % [num(s.value), num(s.position), num(s.end),
			"its end" if f.plateau_end else "its start"]
	return "%s %s at %s" % [s.kind, num(s.value), num(s.position)]


## The value a segment starts from (the previous one's, or START).
func _previous_value(i: int) -> float:
	return start if i <= 0 else float(segments[i - 1].value)


## The position a segment starts from (the previous one's end).
func _previous_end(i: int) -> float:
	if i <= 0:
		return 0.0
	var p: Dictionary = segments[i - 1]
	return p.end if p.kind == "PLATEAU" else p.position


## The values a feature may take without breaking a MAX/MIN rule, its own or the next one's.
func value_limits(f: Dictionary) -> Vector2:
	var lo := -180.0
	var hi := 180.0
	var i: int = f.segment
	if i >= 0:
		var prev := _previous_value(i)
		match str(segments[i].kind):
			"MAX": lo = maxf(lo, prev)
			"MIN": hi = minf(hi, prev)
	if i + 1 < segments.size():
		var next: Dictionary = segments[i + 1]
		match str(next.kind):
			"MAX": hi = minf(hi, next.value)
			"MIN": lo = maxf(lo, next.value)
	return Vector2(lo, maxf(lo, hi))


## The positions a feature may take: after the previous position, before the next, <= 1.
## START has none (Vector2(0, 0)).
func position_limits(f: Dictionary) -> Vector2:
	var i: int = f.segment
	if i < 0:
		return Vector2.ZERO
	var s: Dictionary = segments[i]
	var lo := _previous_end(i) + MIN_GAP
	var hi := 1.0
	if s.kind == "PLATEAU" and not f.plateau_end:
		hi = s.end - MIN_GAP
	elif s.kind == "PLATEAU":
		lo = s.position + MIN_GAP
	if (s.kind != "PLATEAU" or f.plateau_end) and i + 1 < segments.size():
		hi = float(segments[i + 1].position) - MIN_GAP
	return Vector2(lo, maxf(lo, hi))


## Moves a feature's value (clamped to its limits, 2 decimals); START takes the closing WAVE
## back to it along (the segment at phase 1 that ends the cycle where it began), so the cycle
## still joins up. Returns the value it got.
func set_value(f: Dictionary, v: float) -> float:
	var lim := value_limits(f)
	v = snappedf(clampf(v, lim.x, lim.y), 0.01)
	if f.segment < 0:
		var last: Dictionary = segments[-1] if not segments.is_empty() else {}
		var closes: bool = not last.is_empty() and last.kind == "WAVE" and absf(last.position - 1.0) < 1e-9 \
			and absf(last.value - start) < 1e-9
		start = v
		if closes:
			last.value = v
	else:
		segments[f.segment].value = v
	return v


## Moves a feature's position (clamped, 2 decimals); returns the position it got.
func set_position(f: Dictionary, p: float) -> float:
	if f.segment < 0:
		return 0.0
	var lim := position_limits(f)
	p = snappedf(clampf(p, lim.x, lim.y), 0.01)
	if f.plateau_end:
		segments[f.segment].end = p
	else:
		segments[f.segment].position = p
	return p
