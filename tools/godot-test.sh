#!/usr/bin/env bash
# The Godot side of the test suite, headless and under Xvfb, every call wrapped in `timeout`
# (a runtime script error can leave Godot running forever).
#   tools/godot-test.sh                 import, runner self-check, tests, screenshot
#   tools/godot-test.sh --filter TEXT   only tests whose "file::method" contains TEXT
#   tools/godot-test.sh --no-screenshot
# Needs tools/setup-godot.sh (run here when missing) and the native library
# (tools/build-native.sh; `make test-godot` runs both). Fails on a failed test, a non-zero exit,
# a timeout, or any SCRIPT ERROR / ERROR: block that points into res:// (our scripts).
# Logs and the screenshot go to $MUYBRIDGE_GODOT_OUT (default out/godot/).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
project="$here/godot_project"
out=${MUYBRIDGE_GODOT_OUT:-$here/out/godot}
mkdir -p "$out"

filter=
screenshot=1
while [ $# -gt 0 ]; do
    case "$1" in
        --filter) filter=${2:?--filter needs TEXT}; shift ;;
        --no-screenshot) screenshot=0 ;;
        *) echo "usage: tools/godot-test.sh [--filter TEXT] [--no-screenshot]" >&2; exit 2 ;;
    esac
    shift
done

godot=$("$here/tools/setup-godot.sh")
log() { printf '[godot-test] %s\n' "$*" >&2; }

# Prints the error blocks of a Godot log that concern our scripts; status 1 if there are any.
# A block is an "ERROR:" or "SCRIPT ERROR:" line and the indented lines under it ("at: ...",
# the GDScript backtrace); it is ours when any of its lines names res://.
our_errors() {
    awk '
        function flush() { if (block != "" && ours) { print block; n++ } block = ""; ours = 0 }
        /^(SCRIPT ERROR|USER SCRIPT ERROR|ERROR|USER ERROR):/ { flush(); block = $0; ours = /res:\/\//; next }
        /^[ \t]/ && block != "" { block = block "\n" $0; if (/res:\/\//) ours = 1; next }
        { flush() }
        END { flush(); exit n > 0 }
    ' "$1"
}

# run_godot NAME LIMIT_S ARGS...: runs godot with a time limit, output to $out/NAME.log.
run_godot() {
    local name=$1 limit=$2
    shift 2
    local rc=0
    timeout -k 10 "$limit" "$godot" "$@" > "$out/$name.log" 2>&1 || rc=$?
    [ "$rc" = 124 ] || [ "$rc" = 137 ] && log "$name: timed out after $limit s (log: $out/$name.log)"
    return "$rc"
}

failures=0
passed=0
skipped=0
fail() { log "FAIL: $*"; failures=$((failures + 1)); }

# 1. Import. On a fresh project Godot aborts at the exit of its first --import when a
#    .gdextension exists ("Index p_index = 1 is out of bounds") unless .godot/extension_list.cfg
#    already names it; writing the file first is what a second import would do.
t0=$SECONDS
mkdir -p "$project/.godot"
find "$project" -name '*.gdextension' -not -path '*/.godot/*' -not -path '*/native/*' -printf 'res://%P\n' \
    | sort > "$project/.godot/extension_list.cfg"
if ! run_godot import 300 --headless --path "$project" --import; then
    cat "$out/import.log" >&2
    fail "godot --import exited non-zero"
elif ! our_errors "$out/import.log" >&2; then
    fail "errors naming res:// during import (log: $out/import.log)"
fi
log "import: $((SECONDS - t0)) s"

# 2. Self-check of the runner on a fixture whose outcome is known (1 passes, 5 fail), so a
#    runner that stopped failing tests cannot pass the suite. Its output stays in the log.
rc=0
run_godot selftest 120 --headless --path "$project" -s res://tests/run.gd -- --dir res://tests/selftest --timeout-ms 500 || rc=$?
expected_lines=(
    "ok    test_runner_selftest.gd::test_passes"
    "FAIL  test_runner_selftest.gd::test_fails_a_check"
    "FAIL  test_runner_selftest.gd::test_fails_on_script_error"
    "FAIL  test_runner_selftest.gd::test_fails_on_script_error_after_await"
    "FAIL  test_runner_selftest.gd::test_fails_on_pushed_error"
    "FAIL  test_runner_selftest.gd::test_fails_when_it_never_finishes"
    "did not finish within 500 ms"
    "godot: 1 passed, 5 failed"
)
selfcheck_ok=1
[ "$rc" = 1 ] || { fail "runner self-check: exit $rc, expected 1"; selfcheck_ok=0; }
for line in "${expected_lines[@]}"; do
    grep -qF "$line" "$out/selftest.log" || { fail "runner self-check: no line '$line'"; selfcheck_ok=0; }
done
our_errors "$out/selftest.log" > /dev/null \
    && { fail "runner self-check: the error scanner missed the fixture's script errors"; selfcheck_ok=0; }
if [ "$selfcheck_ok" = 1 ]; then
    log "runner self-check: the fixture's 1 passing and 5 failing tests were reported as such"
    passed=$((passed + 1))
else
    cat "$out/selftest.log" >&2
fi

# 3. The tests.
args=(--headless --path "$project" -s res://tests/run.gd)
[ -n "$filter" ] && args+=(-- --filter "$filter")
rc=0
run_godot tests 300 "${args[@]}" || rc=$?
grep -vE '^Godot Engine v' "$out/tests.log" || true
summary=$(grep -E '^godot: [0-9]+ passed, [0-9]+ failed' "$out/tests.log" | tail -1 || true)
if [ -n "$summary" ]; then
    n_ok=$(sed -E 's/^godot: ([0-9]+) passed.*/\1/' <<< "$summary")
    n_bad=$(sed -E 's/^godot: [0-9]+ passed, ([0-9]+) failed.*/\1/' <<< "$summary")
    n_skip=$(sed -nE 's/^godot: [0-9]+ passed, [0-9]+ failed, ([0-9]+) skipped.*/\1/p' <<< "$summary")
    passed=$((passed + n_ok))
    failures=$((failures + n_bad))
    skipped=$((skipped + ${n_skip:-0}))
fi
[ "$rc" = 0 ] || [ "$rc" = 1 ] || fail "test runner exited $rc (log: $out/tests.log)"
[ "$rc" = 1 ] && [ -z "$summary" ] && fail "test runner failed without a summary"
[ "$rc" = 0 ] && [ -z "$summary" ] && fail "test runner printed no summary"
if errs=$(our_errors "$out/tests.log"); then :; else
    printf '%s\n' "$errs" >&2
    fail "SCRIPT ERROR or ERROR naming res:// during the tests"
fi

# 4. The addon in an empty project (tools/addon-test.sh: the README's snippet and a plan).
if "$here/tools/addon-test.sh" > "$out/addon.log" 2>&1; then
    passed=$((passed + 1))
    grep -E '^addon' "$out/addon.log" >&2 || true
else
    cat "$out/addon.log" >&2
    fail "the addon in an empty project (tools/addon-test.sh)"
fi

# 5. Screenshots under Xvfb with OpenGL (Mesa llvmpipe); a blank frame fails. The main scene to
#    screenshot.png, the herd scene (scenes/herd.tscn, thesis 9.2.5) to herd.png.
# screenshot NAME SCENE [FRAMES]
screenshot_scene() {
    local name=$1 scene=$2 frames=${3:-10}
    local png="$out/$name.png"
    rm -f "$png"
    local rc=0
    # timeout inside xvfb-run, so that xvfb-run still stops its X server when godot is killed
    timeout -k 10 180 xvfb-run -a -s "-screen 0 1280x720x24 -nolisten tcp" \
        timeout -k 5 120 "$godot" --rendering-driver opengl3 --audio-driver Dummy \
        --resolution 1280x720 --path "$project" -s res://tests/screenshot.gd -- --out "$png" \
        --scene "$scene" --frames "$frames" > "$out/$name.log" 2>&1 || rc=$?
    grep -E '^screenshot:' "$out/$name.log" >&2 || true
    if [ "$rc" != 0 ]; then
        cat "$out/$name.log" >&2
        fail "$name: screenshot test exited $rc (1: blank frame)"
    elif [ ! -s "$png" ]; then
        fail "$name: screenshot test wrote no PNG"
    elif ! our_errors "$out/$name.log" >&2; then
        fail "errors naming res:// during the $name screenshot"
    else
        passed=$((passed + 1))
    fi
}
if [ "$screenshot" = 1 ]; then
    screenshot_scene screenshot res://scenes/main.tscn
    [ -f "$project/scenes/herd.tscn" ] && screenshot_scene herd res://scenes/herd.tscn 40
fi

if [ "$skipped" -gt 0 ]; then
    echo "godot: $passed passed, $failures failed, $skipped skipped"
else
    echo "godot: $passed passed, $failures failed"
fi
[ "$failures" = 0 ]
