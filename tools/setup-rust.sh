#!/usr/bin/env bash
# Idempotent Rust toolchain check/install for godot_project/native/; prints the cargo to use.
#   cargo=$(tools/setup-rust.sh)
# Order: a cargo already on PATH or in ~/.cargo/bin that is new enough -> rustup, if present
# or if its download site answers, installs RUST_TOOLCHAIN -> Debian's rustc-web/cargo-web
# (bookworm-security, Rust 1.96; bookworm's plain rustc 1.63 is too old for the godot crate).
set -euo pipefail

MIN_RUST=1.94          # rust-version of the godot crate 0.5.5 (and of our workspace)
RUST_TOOLCHAIN=1.95.0  # what rustup installs when Rust is missing
RUSTUP_INIT_URL=${MUYBRIDGE_RUSTUP_INIT_URL:-https://static.rust-lang.org/rustup/dist/x86_64-unknown-linux-gnu/rustup-init}

log() { printf '[setup-rust] %s\n' "$*" >&2; }
die() { printf '[setup-rust] error: %s\n' "$*" >&2; exit 1; }

# version_ok CARGO: its rustc (the one beside it, else on PATH) is at least MIN_RUST.
version_ok() {
    local cargo=$1 rustc v
    rustc="$(dirname "$cargo")/rustc"
    [ -x "$rustc" ] || rustc=$(command -v rustc) || return 1
    v=$("$rustc" --version 2>/dev/null | awk '{print $2}') || return 1
    [ -n "$v" ] && [ "$(printf '%s\n%s\n' "$MIN_RUST" "${v%%-*}" | sort -V | head -1)" = "$MIN_RUST" ]
}

find_cargo() {
    local c
    for c in "${CARGO:-}" "$(command -v cargo 2>/dev/null || true)" "$HOME/.cargo/bin/cargo" \
             "${RUSTUP_HOME:-$HOME/.rustup}/toolchains/$RUST_TOOLCHAIN-x86_64-unknown-linux-gnu/bin/cargo" \
             /usr/bin/cargo; do
        # a rustup proxy without a default toolchain answers nothing: version_ok rejects it
        if [ -n "$c" ] && [ -x "$c" ] && version_ok "$c"; then echo "$c"; return 0; fi
    done
    return 1
}

if cargo=$(find_cargo); then
    log "using $("$cargo" --version) ($cargo)"
    echo "$cargo"
    exit 0
fi

rustup=$(command -v rustup 2>/dev/null || true)
[ -n "$rustup" ] || { [ -x "$HOME/.cargo/bin/rustup" ] && rustup=$HOME/.cargo/bin/rustup; } || true
if [ -z "$rustup" ]; then
    tmp=$(mktemp -d)
    trap 'rm -rf "$tmp"' EXIT
    if curl -fsS --max-time 60 -o "$tmp/rustup-init" "$RUSTUP_INIT_URL" 2>/dev/null; then
        log "installing rustup with Rust $RUST_TOOLCHAIN (minimal profile)"
        chmod +x "$tmp/rustup-init"
        "$tmp/rustup-init" -y -q --no-modify-path --profile minimal \
            --default-toolchain "$RUST_TOOLCHAIN" >&2
        rustup=$HOME/.cargo/bin/rustup
    else
        log "rustup's download site is not reachable"
    fi
fi
if [ -n "$rustup" ]; then
    log "installing Rust $RUST_TOOLCHAIN with rustup"
    if "$rustup" toolchain install "$RUST_TOOLCHAIN" --profile minimal >&2; then
        if cargo=$(find_cargo); then log "using $("$cargo" --version) ($cargo)"; echo "$cargo"; exit 0; fi
    fi
    log "rustup could not install $RUST_TOOLCHAIN; trying Debian's packages"
fi

[ "$(id -u)" = 0 ] || die "no Rust >= $MIN_RUST found; install it (rustup, or apt-get install rustc-web cargo-web) or run this as root"
log "installing Debian's rustc-web and cargo-web"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq || log "apt-get update failed; trying the install with the lists we have"
apt-get install -y -qq --no-install-recommends rustc-web cargo-web >/dev/null \
    || die "apt-get install rustc-web cargo-web failed"
cargo=$(find_cargo) || die "Debian's cargo-web is older than Rust $MIN_RUST"
log "using $("$cargo" --version) ($cargo)"
echo "$cargo"
