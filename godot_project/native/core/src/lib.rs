//! Muybridge runtime core: everything the game computes, in plain Rust without Godot, so that
//! `cargo test` covers it. The Godot classes in `muybridge-gdext` only convert types and call in.
//!
//! - `library`: the JSON gait library (validated against the schema's structure and the
//!   Python reader's semantic checks) and its tables (docs/kgts-runtime.md §2)
//! - `expr`: expression ASTs (docs/expression-json.md), their text form, sums of sinusoids
//! - `transition`: Table 10.1 stages and the transitional curves (§3, §4)
//! - `curves`: a gait's adjusted curves at a Froude number, compiled for fast evaluation
//! - `kgts`: the clock, limb schedules, requests and changes, frames (§5-§7)
//! - `plan`: Table 10.2-style plans (§8)
//! - `pose`: joint offsets, bone rotations, forward kinematics, the Godot axis mapping
//! - `planting`: hooves planted where the KGTS flags contact, the trunk moving with the legs
//! - `runtime`: one horse as the game drives it (behind the Godot class `KgtsRuntime`)
//! - `herd`: many horses at once

pub mod curves;
pub mod doc;
pub mod error;
pub mod expr;
pub mod herd;
pub mod json;
pub mod kgts;
pub mod library;
pub mod path;
pub mod plan;
pub mod planting;
pub mod pose;
pub mod runtime;
pub mod terrain;
pub mod transition;
pub mod typed;

pub use error::LoadError;
pub use json::{load_json_file, parse_json};

/// Version of the runtime core (the crate version), shown by the game and checked by tests.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
