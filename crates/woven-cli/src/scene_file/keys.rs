//! The keys of a `*Desc` type, read from serde itself.
//!
//! A derived `Deserialize` of a struct hands the struct's field names (as written in the file,
//! after any `rename`) to [`serde::Deserializer::deserialize_struct`]. [`keys`] offers it a
//! deserializer that records them and stops. Every key table of the scene format (which keys a
//! kind accepts, which keys the reference must document) is therefore a Desc type's own field
//! list and cannot drift from it.

use std::fmt;

use serde::de::{self, DeserializeOwned, Visitor};

/// The keys of `T`, a struct with a derived `Deserialize`, in declaration order.
///
/// # Panics
///
/// If `T` does not deserialise as a struct: a mistake in this crate's types, never in user
/// data (the unit tests call it on every Desc type).
pub fn keys<T: DeserializeOwned>() -> &'static [&'static str] {
    match T::deserialize(KeyRecorder) {
        Err(Recorded(Some(keys))) => keys,
        _ => panic!(
            "{} does not deserialise as a struct",
            std::any::type_name::<T>()
        ),
    }
}

/// A deserializer that only answers `deserialize_struct`, with the field names it is given.
struct KeyRecorder;

/// What [`KeyRecorder`] found: the field names, or `None` for anything but a struct.
#[derive(Debug)]
struct Recorded(Option<&'static [&'static str]>);

impl fmt::Display for Recorded {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("key recorder: not a struct")
    }
}

impl std::error::Error for Recorded {}

impl de::Error for Recorded {
    fn custom<T: fmt::Display>(_msg: T) -> Self {
        Recorded(None)
    }
}

impl<'de> de::Deserializer<'de> for KeyRecorder {
    type Error = Recorded;

    fn deserialize_any<V: Visitor<'de>>(self, _visitor: V) -> Result<V::Value, Recorded> {
        Err(Recorded(None))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        _visitor: V,
    ) -> Result<V::Value, Recorded> {
        Err(Recorded(Some(fields)))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
        ignored_any
    }
}

#[cfg(test)]
mod tests {
    use serde::Deserialize;

    use super::keys;

    #[derive(Deserialize)]
    #[allow(dead_code)]
    struct Two {
        a: u32,
        #[serde(rename = "move")]
        shift: Option<u32>,
    }

    #[test]
    fn keys_are_the_field_names_as_written() {
        assert_eq!(keys::<Two>(), ["a", "move"]);
    }

    #[test]
    #[should_panic(expected = "does not deserialise as a struct")]
    fn a_non_struct_is_a_programming_error() {
        keys::<Vec<u32>>();
    }
}
