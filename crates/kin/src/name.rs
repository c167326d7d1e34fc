//! The name of an enum value as the scene file spells it: read from the enum's own serde
//! derive (`#[serde(rename_all = "kebab-case")]` and friends), so that the spelling has one home.
//! Every crate's `as_str`, the summary's printing and the Python binding's names call
//! [`serde_name`] instead of repeating the spellings in a `match`.
//!
//! ```
//! #[derive(serde::Serialize)]
//! #[serde(rename_all = "kebab-case")]
//! enum Method { Astar, RandomWalk }
//!
//! assert_eq!(twolink_kin::name::serde_name(&Method::RandomWalk), "random-walk");
//! assert_eq!(twolink_kin::name::serde_name(&Method::Astar), "astar");
//! // not a unit variant: no name
//! assert_eq!(twolink_kin::name::serde_name(&1.5), "");
//! ```

use serde::Serialize;
use serde::ser::{self, Impossible};

/// The serde name of a unit variant (`Method::RandomWalk` → `"random-walk"`), through a
/// newtype wrapper if there is one; the empty string for any other value.
pub fn serde_name<T: Serialize + ?Sized>(value: &T) -> &'static str {
    value.serialize(VariantName).unwrap_or("")
}

/// A serializer that accepts only a unit variant and answers its name.
struct VariantName;

/// What [`VariantName`] says about anything but a unit variant.
#[derive(Debug)]
struct NotAName;

impl std::fmt::Display for NotAName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("not a unit variant")
    }
}

impl std::error::Error for NotAName {}

impl ser::Error for NotAName {
    fn custom<M: std::fmt::Display>(_msg: M) -> Self {
        NotAName
    }
}

macro_rules! reject {
    ($($method:ident($($ty:ty),*);)*) => {
        $(fn $method(self $(, _: $ty)*) -> Result<&'static str, NotAName> { Err(NotAName) })*
    };
}

impl ser::Serializer for VariantName {
    type Ok = &'static str;
    type Error = NotAName;
    type SerializeSeq = Impossible<&'static str, NotAName>;
    type SerializeTuple = Impossible<&'static str, NotAName>;
    type SerializeTupleStruct = Impossible<&'static str, NotAName>;
    type SerializeTupleVariant = Impossible<&'static str, NotAName>;
    type SerializeMap = Impossible<&'static str, NotAName>;
    type SerializeStruct = Impossible<&'static str, NotAName>;
    type SerializeStructVariant = Impossible<&'static str, NotAName>;

    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
    ) -> Result<&'static str, NotAName> {
        Ok(variant)
    }

    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<&'static str, NotAName> {
        value.serialize(self)
    }

    reject! {
        serialize_bool(bool); serialize_i8(i8); serialize_i16(i16); serialize_i32(i32);
        serialize_i64(i64); serialize_u8(u8); serialize_u16(u16); serialize_u32(u32);
        serialize_u64(u64); serialize_f32(f32); serialize_f64(f64); serialize_char(char);
        serialize_str(&str); serialize_bytes(&[u8]); serialize_none(); serialize_unit();
        serialize_unit_struct(&'static str);
    }

    fn serialize_some<T: Serialize + ?Sized>(self, _: &T) -> Result<&'static str, NotAName> {
        Err(NotAName)
    }

    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<&'static str, NotAName> {
        Err(NotAName)
    }

    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, NotAName> {
        Err(NotAName)
    }

    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, NotAName> {
        Err(NotAName)
    }

    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, NotAName> {
        Err(NotAName)
    }

    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, NotAName> {
        Err(NotAName)
    }

    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, NotAName> {
        Err(NotAName)
    }

    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self::SerializeStruct, NotAName> {
        Err(NotAName)
    }

    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, NotAName> {
        Err(NotAName)
    }
}

#[cfg(test)]
mod tests {
    use super::serde_name;

    #[derive(serde::Serialize)]
    #[serde(rename_all = "snake_case")]
    enum Kind {
        GoalXyM,
        #[serde(rename = "given")]
        Waypoints,
        #[allow(dead_code)]
        Tuple(u8),
    }

    #[derive(serde::Serialize)]
    struct Wrapper(Kind);

    #[test]
    fn renames_are_honoured_and_other_values_have_no_name() {
        assert_eq!(serde_name(&Kind::GoalXyM), "goal_xy_m");
        assert_eq!(serde_name(&Kind::Waypoints), "given");
        assert_eq!(serde_name(&Wrapper(Kind::GoalXyM)), "goal_xy_m");
        assert_eq!(serde_name(&Kind::Tuple(3)), "");
        assert_eq!(serde_name("text"), "");
        assert_eq!(serde_name(&Some(Kind::GoalXyM)), "");
    }
}
