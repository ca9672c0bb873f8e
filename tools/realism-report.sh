#!/usr/bin/env bash
# Regenerates results/realism/: the grounded-motion measure (`muybridge realism`) of the Table
# 10.2 plan, of the 60 s controller sweep (data/sessions/sweep-60s.mid) and of the 58 s turning
# session (data/sessions/turns-58s.mid: full left, full right and half right at each gait; on
# the flat and on the game's hills, godot_project/data/hills.terrain.json) in
# the reference trace, the Godot telemetry and (the plan and the sweep) the exported USD stage,
# the plots,
# side-view shots of the four gaits at touchdown and mid-stance (Xvfb) and the README's tables
# (tools/realism_tables.py). Needs
# `make setup-godot native`.
#   tools/realism-report.sh [OUT_DIR]        (default results/realism)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=$(realpath -m "${1:-$here/results/realism}")
py="$here/.venv/bin/muybridge"
godot=$("$here/tools/setup-godot.sh")
lib="$here/godot_project/data/horse.gaits.json"
plan="$here/data/plans/table_10_2.toml"
session="$here/data/sessions/sweep-60s.mid"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$out"

# the session (a script of slider moves and Transition presses) as the game reads it
"$py" midi script "$here/data/sessions/sweep-60s.json" --out "$session" >/dev/null
turns="$here/data/sessions/turns-58s.mid"
"$py" midi script "$here/data/sessions/turns-58s.json" --out "$turns" >/dev/null

# reference traces (planted poses of the Python reference KGTS)
"$py" kgts run "$plan" --library "$lib" --trace "$tmp/plan-ref.jsonl" >/dev/null
"$py" kgts run --session "$session" --mode automatic --auto-check button --library "$lib" \
    --trace "$tmp/session-ref.jsonl" >/dev/null
"$py" kgts run --session "$turns" --library "$lib" --trace "$tmp/turns-ref.jsonl" >/dev/null
hills="$here/godot_project/data/hills.terrain.json"
"$py" kgts run --session "$turns" --library "$lib" --trace "$tmp/hills-ref.jsonl" \
    --terrain "$hills" >/dev/null
# the game, headless at a fixed 1/60 s step
timeout -k 10 600 "$godot" --headless --path "$here/godot_project" -- --plan "$plan" \
    --telemetry "$tmp/plan-godot.jsonl" --no-midi-devices >/dev/null 2>&1
timeout -k 10 600 "$godot" --headless --path "$here/godot_project" -- --midi "$session" \
    --mode automatic --auto-check button --telemetry "$tmp/session-godot.jsonl" \
    --no-midi-devices >/dev/null 2>&1
timeout -k 10 600 "$godot" --headless --path "$here/godot_project" -- --midi "$turns" \
    --telemetry "$tmp/turns-godot.jsonl" --no-midi-devices >/dev/null 2>&1
timeout -k 10 600 "$godot" --headless --path "$here/godot_project" -- --midi "$turns" \
    --terrain "$hills" --telemetry "$tmp/hills-godot.jsonl" --no-midi-devices >/dev/null 2>&1
# the USD export of the plan and of the sweep at 60 time codes a second (the skinned mesh's
# lowest hoof vertex)
"$py" export usd --out "$tmp/plan.usdc" --plan "$plan" --fps 60 >/dev/null
"$py" export usd --out "$tmp/session.usdc" --session "$session" --mode automatic \
    --auto-check button --gaits "" --fps 60 >/dev/null

# `realism` exits 1 when a segment misses the bar: the report is written all the same
# (from the temporary directory, so each report's "source" is the trace's name, not a path)
for name in plan-ref plan-godot session-ref session-godot turns-ref turns-godot hills-ref \
        hills-godot; do
    (cd "$tmp" && "$py" realism "$name.jsonl" --out "$out/$name.json" >/dev/null) || true
done
(cd "$tmp" && "$py" realism plan.usdc --out "$out/plan-usd.json" >/dev/null) || true
(cd "$tmp" && "$py" realism session.usdc --out "$out/session-usd.json" >/dev/null) || true
(cd "$tmp" && "$py" realism plan-ref.jsonl --plot "$out/plots" >/dev/null) || true

for g in walk:1.0 trot:2.0 canter:3.0 gallop:4.0; do
    timeout -k 10 300 xvfb-run -a -s "-screen 0 1280x720x24 -nolisten tcp" \
        timeout -k 5 280 "$godot" --rendering-driver opengl3 --audio-driver Dummy \
        --resolution 1280x720 --path "$here/godot_project" -s res://tests/realism_shots.gd -- \
        --out-prefix "$out/${g%%:*}" --froude "${g##*:}" 2>&1 | grep '^realism_shots:' || true
done
"$here/.venv/bin/python" "$here/tools/realism_tables.py" --dir "$out"  # the README's tables
echo "realism report in $out"
