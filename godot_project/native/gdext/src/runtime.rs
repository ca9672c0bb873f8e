use godot::classes::ProjectSettings;
use godot::prelude::*;

use crate::convert::json_to_variant;

/// The native runtime: `MuybridgeRuntime.new()`.
#[derive(GodotClass)]
#[class(base = RefCounted, init, tool)]
pub struct MuybridgeRuntime {
    last_error: GString,
}

#[godot_api]
impl MuybridgeRuntime {
    /// Version of the native runtime core (`MuybridgeRuntime.version()`).
    #[func]
    fn version() -> GString {
        muybridge_core::VERSION.into()
    }

    /// Loads a JSON file (`res://`, `user://` or a filesystem path) with the core's loader.
    /// Returns the document (Dictionary, Array, String, float, int, bool) or null on failure;
    /// then `last_error()` says `FILE:LINE: message (hint: ...)`.
    #[func]
    fn load_json(&mut self, path: GString) -> Variant {
        let fs_path = ProjectSettings::singleton()
            .globalize_path(&path)
            .to_string();
        match muybridge_core::load_json_file(std::path::Path::new(&fs_path)) {
            Ok(doc) => {
                self.last_error = GString::new();
                json_to_variant(&doc)
            }
            Err(err) => {
                self.last_error = GString::from(err.to_string().as_str());
                Variant::nil()
            }
        }
    }

    /// The error of the last failed `load_json`, or "" after a success.
    #[func]
    fn last_error(&self) -> GString {
        self.last_error.clone()
    }
}
