//! Conversions between the core's types and Godot's.

use godot::prelude::*;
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
