#!/usr/bin/env bash
# The Godot addon in an empty project, with nothing else from this repository: package it
# (tools/package-addon.sh), import the project headless, then run README.md's "use the horse
# in your own game" script as written and a plan through KgtsHorse (res://addon_test.gd,
# written below), and open a scene with a KgtsHorse in the editor. Exit 0 when it all works;
# needs the native library built.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
godot=$("$here/tools/setup-godot.sh")
proj=$(mktemp -d)
trap 'rm -rf "$proj"' EXIT
"$here/tools/package-addon.sh" "$proj" >/dev/null
cat > "$proj/project.godot" <<'CFG'
config_version=5

[application]

config/name="Muybridge addon test"

[editor_plugins]

enabled=PackedStringArray("res://addons/muybridge/plugin.cfg")
CFG
# the README's snippet, as written
python3 - "$here/README.md" "$proj/main.gd" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
m = re.search(r"<!-- addon-snippet[^>]*-->\n```gdscript\n(.*?)```", text, re.S)
if not m:
    sys.exit("addon-test: README.md has no addon-snippet block")
lines = m.group(1).strip().splitlines()
if len([ln for ln in lines if ln.strip()]) > 15:
    sys.exit(f"addon-test: the README snippet has more than 15 lines of code")
open(sys.argv[2], "w").write(m.group(1))
PY
cat > "$proj/plan.toml" <<'PLAN'
[[step]]
gait = "walk"
froude = 1.0
cycles = 2

[[step]]
gait = "trot"
froude = 2.0
cycles = 3
PLAN
cat > "$proj/addon_test.gd" <<'GD'
extends SceneTree
# Run with --fixed-fps 60: every frame is 1/60 s of the horses' clocks (their own _process).
# 1. the README scene for 4 s: a trotting horse at the library's trot speed, signals, a
#    skinned body; 2. a plan through KgtsHorse.play_plan: walk then trot, to its end, on the
#    addon's hills (every footfall on the terrain).
var scene: Node3D
var frames := 0
var gaits := []
var footfalls := 0
var phase := 1
var planned: KgtsHorse
var plan_gaits := []
var plan_footfalls := []

func _initialize() -> void:
	scene = Node3D.new()
	scene.set_script(load("res://main.gd"))
	root.add_child(scene)
	scene.horse.gait_changed.connect(func(g): gaits.append(g))
	scene.horse.footfall.connect(func(_l, _p): footfalls += 1)

func _fail(msg: String) -> bool:
	printerr("addon_test: FAIL: " + msg)
	quit(1)
	return true

func _process(_delta: float) -> bool:
	frames += 1
	if phase == 1:
		if frames < 240:
			return false
		var h: KgtsHorse = scene.horse
		if h.error != "":
			return _fail(h.error)
		if not gaits.has("trot"):
			return _fail("no gait_changed(trot): %s" % [gaits])
		if footfalls < 8:
			return _fail("%d footfalls in 4 s of trot" % footfalls)
		var v: float = h.get_frame().get("velocity", 0.0)
		if v < 3.0 or absf(h.distance() - 4.0 * v) > 0.5:
			return _fail("travelled %.2f m in 4 s of trot at %.2f m/s" % [h.distance(), v])
		var skins := h.find_children("*", "MeshInstance3D", true, false).filter(
			func(m): return m.visible and m.skin != null)
		if skins.size() != 1:
			return _fail("the horse shows %d skinned meshes" % skins.size())
		print("addon_test: README scene: gaits %s, %d footfalls, %.1f m" % [gaits, footfalls, h.distance()])
		planned = KgtsHorse.new()
		planned.terrain = "res://addons/muybridge/data/hills.terrain.json"
		root.add_child(planned)
		planned.gait_changed.connect(func(g): plan_gaits.append(g))
		planned.footfall.connect(func(_l, p): plan_footfalls.append(p))
		if not planned.play_plan("res://plan.toml"):
			return _fail("play_plan: " + planned.error)
		phase = 2
		return false
	if planned.is_plan_finished():
		if not (plan_gaits.has("walk") and plan_gaits.has("trot")):
			return _fail("the plan showed gaits %s" % [plan_gaits])
		var off := 0.0
		var climb := Vector2(INF, -INF)
		for p in plan_footfalls:
			off = maxf(off, absf(p.y - planned.ground_height(p)))
			climb = Vector2(minf(climb.x, p.y), maxf(climb.y, p.y))
		if plan_footfalls.size() < 8 or off > 0.005 or climb.y - climb.x < 0.05:
			return _fail("%d footfalls on the hills, %.4f m off the ground, over %.3f m of height" % [
				plan_footfalls.size(), off, climb.y - climb.x])
		print("addon_test: plan: gaits %s, %.1f m on the hills (%d footfalls within %.1f mm of them), ok" % [
			plan_gaits, planned.distance(), plan_footfalls.size(), 1000.0 * off])
		quit(0)
		return true
	if frames > 60 * 60:
		return _fail("the plan did not finish in 60 s")
	return false
GD
# a glTF from `muybridge export gltf` through Godot's own scene importer (the addon's copy is
# kept as is): it must import without a warning
cp "$here/godot_project/data/horse_body.glb" "$proj/imported_horse.glb"
mkdir -p "$proj/.godot"
echo "res://addons/muybridge/muybridge.gdextension" > "$proj/.godot/extension_list.cfg"
timeout 300 "$godot" --headless --path "$proj" --import > "$proj/import.log" 2>&1 || { cat "$proj/import.log" >&2; echo "addon-test: import failed" >&2; exit 1; }
if grep -B1 -A2 -E "^(WARNING|ERROR)" "$proj/import.log" | grep -q -i "glb\|gltf\|imported_horse"; then
    grep -A2 -E "^(WARNING|ERROR)" "$proj/import.log" >&2
    echo "addon-test: FAIL: Godot's importer warned about the glTF" >&2
    exit 1
fi
[ -f "$proj/.godot/imported/imported_horse.glb-"*.scn ] || { echo "addon-test: FAIL: the glTF was not imported" >&2; ls "$proj/.godot/imported" >&2; exit 1; }
echo "addon_test: Godot's importer took the glTF without a warning"
rc=0
timeout 300 "$godot" --headless --fixed-fps 60 --path "$proj" -s res://addon_test.gd > "$proj/run.log" 2>&1 || rc=$?
grep -E "addon_test|SCRIPT ERROR|ERROR: .*res://" "$proj/run.log" >&2 || true
if [ "$rc" != 0 ] || grep -q "SCRIPT ERROR" "$proj/run.log"; then
    tail -30 "$proj/run.log" >&2
    echo "addon-test: FAIL" >&2
    exit 1
fi
# the editor: a scene with a KgtsHorse opens and previews (the node is a @tool, the native
# classes are tool classes) without an error
cat > "$proj/horse.tscn" <<'TSCN'
[gd_scene load_steps=2 format=3]

[ext_resource type="Script" path="res://addons/muybridge/kgts_horse.gd" id="1"]

[node name="Horse" type="Node3D"]
script = ExtResource("1")
froude = 3.0
TSCN
timeout 300 "$godot" --headless --audio-driver Dummy -e --path "$proj" --quit-after 300 res://horse.tscn > "$proj/editor.log" 2>&1 || true
if grep -E "SCRIPT ERROR|^ERROR" "$proj/editor.log" >&2; then
    echo "addon-test: FAIL: errors in the editor with a KgtsHorse in the scene" >&2
    exit 1
fi
echo "addon_test: the editor opens a scene with a KgtsHorse without errors"
echo "addon-test: ok"
