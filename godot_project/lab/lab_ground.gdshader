// The Lab's ground: a light grid in world coordinates (thin lines every metre, bold every 5 m)
// so that the horse's speed, drift and turns read against it from any viewpoint.
shader_type spatial;
render_mode diffuse_lambert, specular_disabled;

uniform vec3 base : source_color = vec3(0.46, 0.47, 0.44);
uniform vec3 line : source_color = vec3(0.78, 0.79, 0.76);

varying vec3 world_pos;

void vertex() {
	world_pos = (MODEL_MATRIX * vec4(VERTEX, 1.0)).xyz;
}

float grid(vec2 p, float half_width) {
	vec2 d = abs(fract(p + 0.5) - 0.5);
	vec2 fw = max(fwidth(p), vec2(1e-4));
	vec2 on = 1.0 - smoothstep(vec2(half_width) - fw, vec2(half_width) + fw, d);
	return max(on.x, on.y);
}

void fragment() {
	vec2 p = world_pos.xz;
	float metre = grid(p, 0.012);
	float five = grid(p / 5.0, 0.006);
	vec3 col = mix(base, line, max(metre * 0.45, five * 0.9));
	ALBEDO = col;
	ROUGHNESS = 0.95;
}
