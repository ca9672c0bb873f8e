//! Checked access to a JSON document: every value knows its path inside the document
//! (`$.gaits.trot.kinematics.froude[3]`), so a structural problem is reported where it is, the
//! way the Python reader (jsonschema) reports it.

use serde_json::{Map, Value};

/// A problem at a path inside a document (turned into a `LoadError` by the caller, which
/// knows the file).
#[derive(Debug, Clone, PartialEq)]
pub struct DocError {
    pub path: String,
    pub message: String,
}

impl DocError {
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> Self {
        DocError {
            path: path.into(),
            message: message.into(),
        }
    }
}

impl std::fmt::Display for DocError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path, self.message)
    }
}

pub type DocResult<T> = Result<T, DocError>;

/// A value and its path.
#[derive(Clone)]
pub struct Node<'a> {
    pub value: &'a Value,
    pub path: String,
}

/// What kind of JSON value this is, in jsonschema's words.
pub fn type_name(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "boolean",
        Value::Number(n) if n.is_i64() || n.is_u64() => "integer",
        Value::Number(_) => "number",
        Value::String(_) => "string",
        Value::Array(_) => "array",
        Value::Object(_) => "object",
    }
}

impl<'a> Node<'a> {
    pub fn root(value: &'a Value) -> Node<'a> {
        Node {
            value,
            path: "$".to_string(),
        }
    }

    pub fn error(&self, message: impl Into<String>) -> DocError {
        DocError::new(self.path.clone(), message)
    }

    fn expected(&self, what: &str) -> DocError {
        let shown = short(self.value);
        self.error(format!(
            "expected {what}, got {} {shown}",
            type_name(self.value)
        ))
    }

    /// An object with exactly these fields allowed, `required` among them.
    pub fn object(
        &self,
        required: &[&str],
        optional: &[&str],
    ) -> DocResult<&'a Map<String, Value>> {
        let map = self
            .value
            .as_object()
            .ok_or_else(|| self.expected("an object"))?;
        for key in required {
            if !map.contains_key(*key) {
                return Err(self.error(format!("missing the required field \"{key}\"")));
            }
        }
        for key in map.keys() {
            if !required.contains(&key.as_str()) && !optional.contains(&key.as_str()) {
                return Err(self.error(format!(
                    "unexpected field \"{key}\" (allowed: {})",
                    required
                        .iter()
                        .chain(optional.iter())
                        .copied()
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        }
        Ok(map)
    }

    /// An object with at least these fields (others allowed).
    pub fn open_object(&self, required: &[&str]) -> DocResult<&'a Map<String, Value>> {
        let map = self
            .value
            .as_object()
            .ok_or_else(|| self.expected("an object"))?;
        for key in required {
            if !map.contains_key(*key) {
                return Err(self.error(format!("missing the required field \"{key}\"")));
            }
        }
        Ok(map)
    }

    /// Field `key` of an object node (the caller has checked it is there, or it is optional:
    /// then `None`).
    pub fn get(&self, key: &str) -> Option<Node<'a>> {
        self.value
            .as_object()
            .and_then(|m| m.get(key))
            .map(|v| Node {
                value: v,
                path: format!("{}.{key}", self.path),
            })
    }

    /// Field `key`, required.
    pub fn at(&self, key: &str) -> DocResult<Node<'a>> {
        self.get(key)
            .ok_or_else(|| self.error(format!("missing the required field \"{key}\"")))
    }

    pub fn array(&self) -> DocResult<&'a Vec<Value>> {
        self.value
            .as_array()
            .ok_or_else(|| self.expected("an array"))
    }

    /// The items of an array node, with their paths, checked for a length range.
    pub fn items(&self, min: usize, max: Option<usize>) -> DocResult<Vec<Node<'a>>> {
        let items = self.array()?;
        if items.len() < min {
            return Err(self.error(format!("has {} items, needs at least {min}", items.len())));
        }
        if let Some(max) = max {
            if items.len() > max {
                return Err(self.error(format!("has {} items, allows at most {max}", items.len())));
            }
        }
        Ok(items
            .iter()
            .enumerate()
            .map(|(i, v)| Node {
                value: v,
                path: format!("{}[{i}]", self.path),
            })
            .collect())
    }

    pub fn number(&self) -> DocResult<f64> {
        match self.value {
            Value::Number(n) => n
                .as_f64()
                .filter(|x| x.is_finite())
                .ok_or_else(|| self.error("expected a finite number")),
            _ => Err(self.expected("a number")),
        }
    }

    /// A whole number (JSON integer) `>= min`.
    pub fn integer(&self, min: i64) -> DocResult<i64> {
        let i = match self.value {
            Value::Number(n) => n.as_i64(),
            _ => None,
        }
        .ok_or_else(|| self.expected("an integer"))?;
        if i < min {
            return Err(self.error(format!("{i} must be at least {min}")));
        }
        Ok(i)
    }

    pub fn string(&self) -> DocResult<&'a str> {
        self.value.as_str().ok_or_else(|| self.expected("a string"))
    }

    pub fn boolean(&self) -> DocResult<bool> {
        self.value
            .as_bool()
            .ok_or_else(|| self.expected("a boolean"))
    }

    /// A string that must be one of `allowed`.
    pub fn one_of(&self, allowed: &[&str]) -> DocResult<&'a str> {
        let s = self.value.as_str().filter(|s| allowed.contains(s));
        s.ok_or_else(|| self.error(not_one_of(self.value, allowed)))
    }
}

/// The message of a value outside its enum, in jsonschema's words.
pub fn not_one_of(v: &Value, allowed: &[&str]) -> String {
    let names: Vec<String> = allowed.iter().map(|a| format!("\"{a}\"")).collect();
    format!("{} is not one of {}", short(v), names.join(", "))
}

/// A value as a short text for messages (long ones cut).
pub fn short(v: &Value) -> String {
    let text = v.to_string();
    if text.chars().count() > 40 {
        let cut: String = text.chars().take(37).collect();
        format!("{cut}...")
    } else {
        text
    }
}
