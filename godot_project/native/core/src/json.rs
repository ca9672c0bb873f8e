//! Reading JSON documents (gait libraries, plans, test vectors) with errors that name the file
//! and the line, so a hand-edited file that breaks is easy to fix.

use std::path::Path;

use serde_json::Value;

use crate::LoadError;

/// Parses `text` as one JSON document; `origin` names it in errors (usually the file path).
pub fn parse_json(text: &str, origin: &str) -> Result<Value, LoadError> {
    serde_json::from_str(text).map_err(|err| {
        let message = describe(&err);
        let mut e = LoadError::new(origin, message);
        // serde_json reports line 0 only for errors without a position (I/O), never for text.
        if err.line() > 0 {
            e = e.at(err.line(), err.column());
        }
        if err.classify() == serde_json::error::Category::Eof {
            e = e.with_hint("the file ends early: a bracket or quote is not closed");
        }
        e
    })
}

/// Reads and parses a JSON file.
pub fn load_json_file(path: &Path) -> Result<Value, LoadError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|err| {
        let e = LoadError::new(&origin, format!("cannot read: {err}"));
        match err.kind() {
            std::io::ErrorKind::NotFound => {
                e.with_hint("check the path; it is relative to the working directory")
            }
            std::io::ErrorKind::InvalidData => e.with_hint("JSON files must be UTF-8"),
            _ => e,
        }
    })?;
    parse_json(&text, &origin)
}

/// serde_json's message without its own " at line L column C" suffix (we print the place as
/// FILE:LINE: in front, like every Muybridge error).
fn describe(err: &serde_json::Error) -> String {
    let full = err.to_string();
    let suffix = format!(" at line {} column {}", err.line(), err.column());
    let bare = full.strip_suffix(&suffix).unwrap_or(&full);
    format!("invalid JSON: {bare}")
}
