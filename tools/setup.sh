#!/usr/bin/env bash
# Idempotent setup of everything the project needs, on a fresh machine or a warm one.
#   tools/setup.sh            Python environment (.venv) with the pinned requirements.lock
# Heavy downloads and builds are cached outside the clone (MUYBRIDGE_CACHE, default
# /var/cache/muybridge, falling back to ~/.cache/muybridge when that is not writable), so a
# fresh clone on a warm machine is ready in seconds.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"

# shellcheck source=tools/cache-dir.sh
source "$here/tools/cache-dir.sh"

UV_VERSION=0.13.14
PYTHON=${MUYBRIDGE_PYTHON:-python3}

log() { printf '[setup] %s\n' "$*" >&2; }
die() { printf '[setup] error: %s\n' "$*" >&2; exit 1; }

# 1. uv (fast, reproducible installs from a shared wheel cache), bootstrapped with pip once.
uv_root="$MUYBRIDGE_CACHE/uv-$UV_VERSION"
uv="$uv_root/bin/uv"
if [ ! -x "$uv" ]; then
    log "bootstrapping uv $UV_VERSION into $uv_root"
    "$PYTHON" -m venv "$uv_root.tmp.$$"
    "$uv_root.tmp.$$/bin/pip" install -q "uv==$UV_VERSION"
    rm -rf "$uv_root" && mv "$uv_root.tmp.$$" "$uv_root"
    # the venv's scripts carry the tmp path in their shebang; uv itself is a static binary
fi
export UV_CACHE_DIR="$MUYBRIDGE_CACHE/uv-cache"
export UV_LINK_MODE=copy

# 2. A C compiler and the interpreter's headers: installing the package compiles the GE
#    mapper's C extension (setup.py). Debian: gcc and pythonX.Y-dev, installed when root.
need_c_toolchain() {
    local include
    include=$("$PYTHON" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')
    command -v "${CC:-cc}" >/dev/null && [ -f "$include/Python.h" ] && return 0
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        local pkgs=gcc
        case "$include" in /usr/include/python3*) pkgs="$pkgs $(basename "$include")-dev" ;; esac
        log "installing $pkgs (C compiler, Python headers) with apt-get"
        apt-get update -qq || log "apt-get update failed; trying the install with the lists we have"
        # shellcheck disable=SC2086
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $pkgs \
            >/dev/null || die "apt-get install $pkgs failed"
    fi
    command -v "${CC:-cc}" >/dev/null || die "no C compiler (cc); install gcc"
    [ -f "$include/Python.h" ] || die "no Python headers in $include; install them (Debian: python3-dev)"
}

# 3. .venv with exactly requirements.lock, plus this package in editable mode (which builds
#    optimizer/muybridge/ge/_cmapper*.so in place; the stamp covers its source, so changing
#    the C code rebuilds it here).
stamp=.venv/.muybridge-stamp
want=$(cat requirements.lock pyproject.toml setup.py optimizer/muybridge/ge/_cmapper.c \
       | sha256sum | cut -d' ' -f1)
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ] && [ -x .venv/bin/python ] \
        && compgen -G "optimizer/muybridge/ge/_cmapper*.so" >/dev/null; then
    log "python environment up to date (.venv)"
else
    log "creating python environment (.venv) from requirements.lock"
    need_c_toolchain
    [ -x .venv/bin/python ] || "$uv" venv -q --python "$PYTHON" .venv
    "$uv" pip sync -q --python .venv/bin/python requirements.lock
    "$uv" pip install -q --python .venv/bin/python --no-deps -e .
    echo "$want" > "$stamp"
fi
