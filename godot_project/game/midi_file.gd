## Standard MIDI File reader (formats 0 and 1, tempo maps, running status, SMPTE division) for
## `--midi SESSION.mid`: returns the channel messages as InputEventMIDI with their time in
## seconds, which the session player injects through Input.parse_input_event, the path a live
## controller's messages take.
extends RefCounted


## {events: [{time, event: InputEventMIDI}] (time order), length: s (last end of track),
## error: "" or one line}
static func read(path: String) -> Dictionary:
	var shown := path
	if not FileAccess.file_exists(path):
		return {"events": [], "length": 0.0, "error": "%s: MIDI session not found" % shown}
	var data := FileAccess.get_file_as_bytes(path)
	var r := _parse(data)
	if r.error != "":
		r.error = "%s: %s" % [shown, r.error]
	return r


static func _u32(d: PackedByteArray, i: int) -> int:
	return (d[i] << 24) | (d[i + 1] << 16) | (d[i + 2] << 8) | d[i + 3]


static func _parse(d: PackedByteArray) -> Dictionary:
	var fail := func(msg: String) -> Dictionary:
		return {"events": [], "length": 0.0, "error": "not a Standard MIDI File: " + msg}
	if d.size() < 14 or d.slice(0, 4).get_string_from_ascii() != "MThd":
		return fail.call("no MThd header")
	var header_len := _u32(d, 4)
	var fmt := (d[8] << 8) | d[9]
	var ntracks := (d[10] << 8) | d[11]
	var division := (d[12] << 8) | d[13]
	if fmt > 1:
		return fail.call("format %d (sessions are format 0 or 1)" % fmt)
	var seconds_per_tick := -1.0  # SMPTE: fixed; else from the tempo map
	if division & 0x8000:
		var fps := 256 - (division >> 8)
		seconds_per_tick = 1.0 / (float(29.97 if fps == 29 else fps) * (division & 0xFF))
	elif division == 0:
		return fail.call("division 0")
	var raw := []  # [tick, order, kind ("tempo"|"msg"|"end"), payload]
	var pos := 8 + header_len
	var order := 0
	for t in ntracks:
		if pos + 8 > d.size() or d.slice(pos, pos + 4).get_string_from_ascii() != "MTrk":
			return fail.call("track %d: no MTrk chunk" % (t + 1))
		var end := pos + 8 + _u32(d, pos + 4)
		if end > d.size():
			return fail.call("track %d: truncated" % (t + 1))
		var i := pos + 8
		var tick := 0
		var status := 0
		while i < end:
			var delta := 0
			while true:
				if i >= end:
					return fail.call("track %d: truncated delta time" % (t + 1))
				var b := d[i]
				i += 1
				delta = (delta << 7) | (b & 0x7F)
				if b < 0x80:
					break
			tick += delta
			if i >= end:
				return fail.call("track %d: event without data" % (t + 1))
			var b0 := d[i]
			if b0 == 0xFF:  # meta
				if i + 2 > end:
					return fail.call("track %d: truncated meta event" % (t + 1))
				var mtype := d[i + 1]
				var r := _varlen(d, i + 2, end)
				if r[0] < 0:
					return fail.call("track %d: bad meta length" % (t + 1))
				var start: int = r[0]
				var n: int = r[1]
				if mtype == 0x51 and n == 3:
					raw.append([tick, order, "tempo", (d[start] << 16) | (d[start + 1] << 8) | d[start + 2]])
				elif mtype == 0x2F:
					raw.append([tick, order, "end", null])
				i = start + n
			elif b0 == 0xF0 or b0 == 0xF7:  # sysex: skipped
				var r := _varlen(d, i + 1, end)
				if r[0] < 0:
					return fail.call("track %d: bad sysex length" % (t + 1))
				i = r[0] + r[1]
			else:
				if b0 >= 0x80:
					status = b0
					i += 1
				elif status == 0:
					return fail.call("track %d: data byte without a status" % (t + 1))
				var hi := status >> 4
				var n := 1 if hi == 0xC or hi == 0xD else 2
				if i + n > end:
					return fail.call("track %d: truncated message" % (t + 1))
				raw.append([tick, order, "msg", [status, d[i], d[i + 1] if n == 2 else 0]])
				i += n
			order += 1
		pos = end
	raw.sort_custom(func(a, b): return a[0] < b[0] or (a[0] == b[0] and a[1] < b[1]))
	var events := []
	var tempo := 500000.0
	var last_tick := 0
	var seconds := 0.0
	var length := 0.0
	for e in raw:
		var dt: int = e[0] - last_tick
		seconds += dt * (seconds_per_tick if seconds_per_tick > 0 else tempo / 1e6 / division)
		last_tick = e[0]
		match e[2]:
			"tempo":
				tempo = float(e[3])
			"end":
				length = maxf(length, seconds)
			"msg":
				var ev := _event(e[3])
				if ev:
					events.append({"time": seconds, "event": ev})
	length = maxf(length, seconds)
	return {"events": events, "length": length, "error": ""}


static func _varlen(d: PackedByteArray, i: int, end: int) -> Array:
	var n := 0
	while i < end:
		var b := d[i]
		i += 1
		n = (n << 7) | (b & 0x7F)
		if b < 0x80:
			return [i, n] if i + n <= end else [-1, 0]
	return [-1, 0]


static func _event(bytes: Array) -> InputEventMIDI:
	var status: int = bytes[0]
	var ev := InputEventMIDI.new()
	ev.message = (status >> 4) as MIDIMessage
	ev.channel = status & 0x0F
	match status >> 4:
		0x8, 0x9:
			ev.pitch = bytes[1]
			ev.velocity = bytes[2]
			if status >> 4 == 0x9 and bytes[2] == 0:
				ev.message = MIDI_MESSAGE_NOTE_OFF
		0xB:
			ev.controller_number = bytes[1]
			ev.controller_value = bytes[2]
		0xA:
			ev.pitch = bytes[1]
			ev.pressure = bytes[2]
		0xC:
			ev.instrument = bytes[1]
		0xD:
			ev.pressure = bytes[1]
		0xE:
			ev.pitch = bytes[1] | (bytes[2] << 7)
		_:
			return null
	return ev
