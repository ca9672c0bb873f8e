#!/usr/bin/env bash
# `cargo fmt --check` and `cargo test` of the Rust workspace godot_project/native/ (the core crate's tests), with the
# target directory cached outside the clone like tools/build-native.sh.
#   tools/test-rust.sh [CARGO TEST ARGS...]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# shellcheck source=tools/cache-dir.sh
source "$here/tools/cache-dir.sh"
cargo=$("$here/tools/setup-rust.sh")
PATH="$(dirname "$cargo"):$PATH"
export PATH
# shellcheck source=tools/cargo-target.sh
source "$here/tools/cargo-target.sh"
cd "$here/godot_project/native"
# formatting is checked where rustfmt is installed (rustup's default profile; not rustc-web)
if "$cargo" fmt --version >/dev/null 2>&1; then
    "$cargo" fmt --check || { echo "[test-rust] run: (cd godot_project/native && cargo fmt)" >&2; exit 1; }
fi
exec nice "$cargo" test --locked --workspace "$@"
