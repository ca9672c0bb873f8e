//! Conversions between the core's types and Godot's.

use godot::classes::ProjectSettings;
use godot::prelude::*;
use muybridge_core::pose::{Quat, Vec3};
use serde_json::Value;

/// JSON integers become int and fractions float (Godot's own JSON parser makes every number a
/// float), so counts and indices keep their type.
pub fn json_to_variant(value: &Value) -> Variant {
    match value {
        Value::Null => Variant::nil(),
        Value::Bool(b) => b.to_variant(),
        Value::Number(n) => match n.as_i64() {
            Some(i) => i.to_variant(),
            None => n.as_f64().unwrap_or(f64::NAN).to_variant(),
        },
        Value::String(s) => GString::from(s.as_str()).to_variant(),
        Value::Array(items) => {
            let mut array = VarArray::new();
            for item in items {
                array.push(&json_to_variant(item));
            }
            array.to_variant()
        }
        Value::Object(fields) => {
            let mut dict = VarDictionary::new();
            for (key, item) in fields {
                dict.set(
                    &GString::from(key.as_str()).to_variant(),
                    &json_to_variant(item),
                );
            }
            dict.to_variant()
        }
    }
}

/// A `res://`, `user://` or filesystem path as a filesystem path.
pub fn fs_path(path: &GString) -> std::path::PathBuf {
    std::path::PathBuf::from(
        ProjectSettings::singleton()
            .globalize_path(path)
            .to_string(),
    )
}

/// Sets `dict[key] = value`.
pub fn dset(dict: &mut VarDictionary, key: &str, value: impl ToGodot) {
    dict.set(&key.to_variant(), &value.to_variant());
}

pub fn vec3(v: Vec3) -> Vector3 {
    Vector3::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

pub fn quat(q: Quat) -> Quaternion {
    Quaternion::new(q[0] as f32, q[1] as f32, q[2] as f32, q[3] as f32)
}

pub fn strings<S: AsRef<str>>(items: impl IntoIterator<Item = S>) -> PackedStringArray {
    let v: Vec<GString> = items
        .into_iter()
        .map(|s| GString::from(s.as_ref()))
        .collect();
    PackedStringArray::from(v.as_slice())
}

pub fn floats(items: &[f64]) -> PackedFloat64Array {
    PackedFloat64Array::from(items)
}

pub fn gs(s: impl AsRef<str>) -> GString {
    GString::from(s.as_ref())
}
