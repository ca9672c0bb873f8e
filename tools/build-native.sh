#!/usr/bin/env bash
# Builds the Rust GDExtension (godot_project/native/) and installs the library where
# godot_project/bin/muybridge.gdextension looks for it (a copy, ignored by git).
#   tools/build-native.sh                      debug build -> godot_project/bin/debug/
#   tools/build-native.sh --release            release build -> godot_project/bin/release/
#   tools/build-native.sh --release --slot debug
#                                              release build into the slot the Debian (editor)
#                                              godot loads, e.g. for benchmarks
# The cargo target directory is cached outside the clone: $MUYBRIDGE_CACHE/cargo-target/muybridge-native
# (clean debug build ~70-290 s on 2 cores, warm no-op ~1 s).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# shellcheck source=tools/cache-dir.sh
source "$here/tools/cache-dir.sh"

profile=debug
slot=
while [ $# -gt 0 ]; do
    case "$1" in
        --release) profile=release ;;
        --slot) slot=${2:?--slot needs debug or release}; shift ;;
        *) echo "usage: tools/build-native.sh [--release] [--slot debug|release]" >&2; exit 2 ;;
    esac
    shift
done
slot=${slot:-$profile}
case "$slot" in debug|release) ;; *) echo "--slot must be debug or release" >&2; exit 2 ;; esac

cargo=$("$here/tools/setup-rust.sh")
PATH="$(dirname "$cargo"):$PATH"
export PATH
# Clones share the target dir: hold a lock from build to copy, so that another clone's build
# cannot replace the library between the two (and rebuild what another clone built last).
# shellcheck source=tools/cargo-target.sh
source "$here/tools/cargo-target.sh"

flags=(--locked -p muybridge-gdext)
[ "$profile" = release ] && flags+=(--release)
(cd "$here/godot_project/native" && nice "$cargo" build "${flags[@]}")

src="$CARGO_TARGET_DIR/$profile/libmuybridge_native.so"
dst="$here/godot_project/bin/$slot/libmuybridge_native.so"
mkdir -p "$(dirname "$dst")"
if ! cmp -s "$src" "$dst" 2>/dev/null; then
    # rename into place: a running editor reloads the new library instead of reading a half copy
    cp "$src" "$dst.tmp.$$" && mv -f "$dst.tmp.$$" "$dst"
    echo "[build-native] installed $profile build as ${dst#"$here"/}" >&2
fi
