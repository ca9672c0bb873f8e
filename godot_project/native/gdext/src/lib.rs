//! Thin Godot classes over `muybridge-core`: convert Godot types, call the core, convert back.
//! Logic belongs in the core, where `cargo test` reaches it. One module per Godot class; a
//! `#[derive(GodotClass)]` type registers itself, it only needs its `mod` line here.

use godot::prelude::*;

mod convert;
mod kgts_herd;
mod kgts_runtime;
mod last_error;
mod library;
mod runtime;
mod terrain;

struct MuybridgeExtension;

#[gdextension]
unsafe impl ExtensionLibrary for MuybridgeExtension {}
