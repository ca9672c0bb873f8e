#!/usr/bin/env bash
# Regenerate requirements.lock from requirements.in (run after changing a dependency).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
source "$here/tools/cache-dir.sh"
"$here/tools/setup.sh" >/dev/null 2>&1 || true
uv="$(ls -d "$MUYBRIDGE_CACHE"/uv-*/bin/uv | tail -1)"
# relative paths: the command uv writes into the file's header names no machine's directory
cd "$here"
UV_CACHE_DIR="$MUYBRIDGE_CACHE/uv-cache" "$uv" pip compile -q --python-version 3.11 \
    requirements.in -o requirements.lock
