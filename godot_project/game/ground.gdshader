// The ground: grass in 5 m tiles with a sandy track along the horse's path (x = 0, towards
// -Z), a line across the track every metre and a bold one every 10 m, so that speed reads.
shader_type spatial;
render_mode diffuse_lambert, specular_disabled;

uniform vec3 grass_a : source_color = vec3(0.20, 0.33, 0.11);
uniform vec3 grass_b : source_color = vec3(0.17, 0.29, 0.10);
uniform vec3 track : source_color = vec3(0.45, 0.35, 0.24);
uniform float track_half_width = 1.6;
// false on open ground (a terrain): grass only, no track, rails or distance lines
uniform bool show_track = true;

varying vec3 world_pos;

void vertex() {
	world_pos = (MODEL_MATRIX * vec4(VERTEX, 1.0)).xyz;
}

float grid_line(float x, float half_width) {
	float d = abs(fract(x + 0.5) - 0.5);
	float fw = max(fwidth(x), 1e-4);
	return 1.0 - smoothstep(half_width - fw, half_width + fw, d);
}

float hash(vec2 p) {
	return fract(sin(dot(p, vec2(12.9898, 78.233))) * 43758.5453);
}

void fragment() {
	vec2 p = world_pos.xz;
	float tile = mod(floor(p.x / 5.0) + floor(p.y / 5.0), 2.0);
	vec3 col = mix(grass_a, grass_b, tile);
	col *= 0.92 + 0.08 * hash(floor(p * 1.5));
	if (show_track) {
		float on_track = 1.0 - smoothstep(track_half_width - 0.1, track_half_width + 0.1, abs(p.x));
		vec3 sand = track * (0.94 + 0.06 * hash(floor(p * 6.0)));
		col = mix(col, sand, on_track);
		float metre = grid_line(p.y, 0.015) * on_track;
		float ten = grid_line(p.y / 10.0, 0.003) * (1.0 - smoothstep(track_half_width + 0.6, track_half_width + 1.2, abs(p.x)));
		col = mix(col, vec3(0.75, 0.70, 0.62), max(metre * 0.35, ten * 0.8));
		float rail = 1.0 - smoothstep(0.025, 0.05, abs(abs(p.x) - track_half_width - 0.05));
		col = mix(col, vec3(0.85, 0.85, 0.82), rail * 0.7);
	}
	ALBEDO = col;
	ROUGHNESS = 0.95;
}
