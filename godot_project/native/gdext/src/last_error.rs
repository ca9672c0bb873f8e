//! The error convention every class shares (API.md): a call returns `false` and keeps the
//! message for `last_error()`; a call that succeeds clears it.

use godot::prelude::*;

pub const NO_LIBRARY: &str = "no library loaded: call load_library() or set_library() first";
pub const EMPTY_LIBRARY: &str = "the KgtsLibrary has no library loaded";

#[derive(Default)]
pub struct LastError(GString);

impl LastError {
    pub fn get(&self) -> GString {
        self.0.clone()
    }

    pub fn record(&mut self, r: Result<(), String>) -> bool {
        match r {
            Ok(()) => {
                self.0 = GString::new();
                true
            }
            Err(e) => {
                self.0 = GString::from(e.as_str());
                false
            }
        }
    }

    /// Runs `f` on the loaded state, or fails with [`NO_LIBRARY`].
    pub fn with<T>(
        &mut self,
        state: Option<&mut T>,
        f: impl FnOnce(&mut T) -> Result<(), String>,
    ) -> bool {
        self.record(state.map_or_else(|| Err(NO_LIBRARY.into()), f))
    }
}
