//! Typed reading of a JSON value: a `Deserialize` type read from a `serde_json::Value`, where
//! a struct is read only from a JSON object (serde_json's own value deserializer also takes
//! an array of the fields in order, which no schema allows), and a failure is named by its
//! path inside the document (`$.gaits.trot.kinematics.froude[3]: invalid type: ...`).

use serde::de::{self, DeserializeOwned, DeserializeSeed, Unexpected, Visitor};
use serde::forward_to_deserialize_any;
use serde_json::Value;
use serde_path_to_error::Segment;

use crate::doc::{DocError, DocResult};

/// `value` as a `T`; a failure at its path under `at` (`$` for a whole document).
pub fn typed<T: DeserializeOwned>(value: &Value, at: &str) -> DocResult<T> {
    serde_path_to_error::deserialize(Strict(value)).map_err(|e| {
        let message = e.inner().to_string();
        let mut segments: Vec<_> = e.path().iter().collect();
        // an unknown field is the fault of the object that has it (as jsonschema says):
        // serde_path_to_error ends the path with the field's own name
        let field = message
            .strip_prefix("unknown field `")
            .and_then(|rest| rest.split('`').next());
        if let (Some(name), Some(Segment::Map { key })) = (field, segments.last()) {
            if key == name {
                segments.pop();
            }
        }
        let mut path = at.to_string();
        for s in segments {
            match s {
                Segment::Seq { .. } => path.push_str(&s.to_string()),
                _ => path.push_str(&format!(".{s}")),
            }
        }
        DocError::new(path, message)
    })
}

/// A borrowed value as a serde deserializer (see the module doc).
struct Strict<'a>(&'a Value);

type Error = serde_json::Error;

fn unexpected(v: &Value) -> Unexpected<'_> {
    match v {
        Value::Null => Unexpected::Unit,
        Value::Bool(b) => Unexpected::Bool(*b),
        Value::Number(n) => match (n.as_u64(), n.as_i64(), n.as_f64()) {
            (Some(u), _, _) => Unexpected::Unsigned(u),
            (_, Some(i), _) => Unexpected::Signed(i),
            (_, _, f) => Unexpected::Float(f.unwrap_or(f64::NAN)),
        },
        Value::String(s) => Unexpected::Str(s),
        Value::Array(_) => Unexpected::Seq,
        Value::Object(_) => Unexpected::Map,
    }
}

impl<'de> de::Deserializer<'de> for Strict<'de> {
    type Error = Error;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        match self.0 {
            Value::Null => visitor.visit_unit(),
            Value::Bool(b) => visitor.visit_bool(*b),
            Value::Number(n) => {
                if let Some(u) = n.as_u64() {
                    visitor.visit_u64(u)
                } else if let Some(i) = n.as_i64() {
                    visitor.visit_i64(i)
                } else {
                    visitor.visit_f64(n.as_f64().unwrap_or(f64::NAN))
                }
            }
            Value::String(s) => visitor.visit_borrowed_str(s),
            Value::Array(items) => visitor.visit_seq(Items(items.iter())),
            Value::Object(map) => visitor.visit_map(Fields(map.iter(), None)),
        }
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        match self.0 {
            Value::Null => visitor.visit_none(),
            _ => visitor.visit_some(self),
        }
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Error> {
        match self.0 {
            Value::Object(map) => visitor.visit_map(Fields(map.iter(), None)),
            other => Err(de::Error::invalid_type(unexpected(other), &visitor)),
        }
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, Error> {
        visitor.visit_newtype_struct(self)
    }

    forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        unit unit_struct seq tuple tuple_struct map enum identifier ignored_any
    }
}

struct Items<'a>(std::slice::Iter<'a, Value>);

impl<'de> de::SeqAccess<'de> for Items<'de> {
    type Error = Error;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, Error> {
        self.0
            .next()
            .map(|v| seed.deserialize(Strict(v)))
            .transpose()
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.0.len())
    }
}

struct Fields<'a>(serde_json::map::Iter<'a>, Option<&'a Value>);

impl<'de> de::MapAccess<'de> for Fields<'de> {
    type Error = Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, Error> {
        match self.0.next() {
            None => Ok(None),
            Some((key, value)) => {
                self.1 = Some(value);
                let key = de::value::BorrowedStrDeserializer::<Error>::new(key.as_str());
                seed.deserialize(key).map(Some)
            }
        }
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, Error> {
        let value = self.1.take().expect("a value follows its key");
        seed.deserialize(Strict(value))
    }
}

/// For a field whose type serde reads with `deserialize_any` (an internally tagged enum, which
/// would also take `["tag", fields...]`): only an object.
pub fn object_only<'de, D, T>(d: D) -> Result<T, D::Error>
where
    D: de::Deserializer<'de>,
    T: DeserializeOwned,
{
    use serde::Deserialize;
    let v = Value::deserialize(d)?;
    if !v.is_object() {
        return Err(de::Error::invalid_type(unexpected(&v), &"an object"));
    }
    T::deserialize(v).map_err(de::Error::custom)
}
