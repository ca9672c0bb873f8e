## Tells a rendered frame from a blank one (the screenshot smoke test's verdict).
extends RefCounted

## At least this many distinct colours (quantised to 5 bits per channel)...
const MIN_DISTINCT_COLOURS := 16
## ...and at least this standard deviation of luminance (0..1) make a frame "not blank".
const MIN_LUMA_STDDEV := 0.02


## Distinct colours and luminance spread of `image`, sampled on a grid of about 200×200 points.
static func measure(image: Image) -> Dictionary:
	var w := image.get_width()
	var h := image.get_height()
	var step := maxi(1, maxi(w, h) / 200)
	var colours := {}
	var n := 0
	var total := 0.0
	var total_sq := 0.0
	for y in range(0, h, step):
		for x in range(0, w, step):
			var c := image.get_pixel(x, y)
			colours[(int(c.r * 31.0) << 10) | (int(c.g * 31.0) << 5) | int(c.b * 31.0)] = true
			var luma := 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b
			total += luma
			total_sq += luma * luma
			n += 1
	var mean := total / maxi(n, 1)
	var variance := maxf(0.0, total_sq / maxi(n, 1) - mean * mean)
	return {"distinct_colours": colours.size(), "luma_stddev": sqrt(variance), "samples": n}


static func is_blank(stats: Dictionary) -> bool:
	return stats.distinct_colours < MIN_DISTINCT_COLOURS or stats.luma_stddev < MIN_LUMA_STDDEV
