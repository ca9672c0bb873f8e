## The blank-frame detector of the screenshot test must be able to say "blank".
extends "res://tests/test_case.gd"

const ImageStats := preload("res://tests/support/image_stats.gd")


func test_uniform_frame_is_blank() -> void:
	var img := Image.create(320, 180, false, Image.FORMAT_RGBA8)
	img.fill(Color(0.3, 0.5, 0.8))
	var s := ImageStats.measure(img)
	check_eq(s.distinct_colours, 1, "colours of a filled image")
	check_near(s.luma_stddev, 0.0, 1e-6, "luma spread of a filled image")
	check(ImageStats.is_blank(s), "a filled image is blank")


func test_two_tone_frame_is_still_blank() -> void:
	# half black, half white: large spread but 2 colours, like a clear colour plus one quad
	var img := Image.create(320, 180, false, Image.FORMAT_RGBA8)
	img.fill(Color.BLACK)
	img.fill_rect(Rect2i(0, 0, 160, 180), Color.WHITE)
	var s := ImageStats.measure(img)
	check_eq(s.distinct_colours, 2, "colours")
	check_near(s.luma_stddev, 0.5, 0.01, "luma spread of half black, half white")
	check(ImageStats.is_blank(s), "two flat colours count as blank")


func test_gradient_frame_is_not_blank() -> void:
	var img := Image.create(256, 64, false, Image.FORMAT_RGBA8)
	for x in 256:
		img.fill_rect(Rect2i(x, 0, 1, 64), Color(x / 255.0, 0.5, 0.5))
	var s := ImageStats.measure(img)
	# every column is sampled (256 / 200 rounds to a step of 1): red takes all 32 5-bit levels
	check_eq(s.distinct_colours, 32, "quantised colours of a red ramp")
	check(not ImageStats.is_blank(s), "a ramp is not blank")
