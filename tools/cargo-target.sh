# Sourced by tools/build-native.sh and tools/test-rust.sh (after cache-dir.sh; $here = the
# clone): the cargo target directory shared by clones on this machine, held under a lock.
# Cargo names path crates by their path inside the workspace, so clones share artifacts and
# fingerprints: a build from another clone can look fresh here (its dep-info lists that clone's
# files, not this one's new ones). When the last build came from another clone, this clone's
# crate sources are touched so cargo rebuilds the workspace crates (not the dependencies).
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$MUYBRIDGE_CACHE/cargo-target/muybridge-native}
mkdir -p "$CARGO_TARGET_DIR"
exec 9>"$CARGO_TARGET_DIR/.muybridge-install.lock"
flock 9
if [ "$(cat "$CARGO_TARGET_DIR/.muybridge-last-clone" 2>/dev/null)" != "$here" ]; then
    find "$here/godot_project/native" -path "$here/godot_project/native/target" -prune -o \
        \( -name '*.rs' -o -name Cargo.toml \) -type f -exec touch {} +
    printf '%s\n' "$here" > "$CARGO_TARGET_DIR/.muybridge-last-clone"
fi
