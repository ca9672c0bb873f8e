//! Muybridge runtime core: everything the game computes, in plain Rust without Godot, so that
//! `cargo test` covers it. The Godot classes in `muybridge-gdext` only convert types and call in.
//!
//! For now it holds the JSON loading plumbing that the gait-library reader will build on; the
//! KGTS (Froude -> gait, adjusters, transitions) comes with the gait-library schema.

pub mod error;
pub mod json;

pub use error::LoadError;
pub use json::{load_json_file, parse_json};

/// Version of the runtime core (the crate version), shown by the game and checked by tests.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
