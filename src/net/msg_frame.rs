//! A `msg` frame read in one pass. [`Frame`](crate::net::wire::Frame) is
//! an internally tagged enum, and serde reads such an enum by first
//! buffering the whole frame (every key and value, as owned copies) to
//! find its `type`; for the frame that carries nearly all traffic that
//! buffering costs more than the rest of the hop. Here a `msg` frame is
//! read straight into its fields.
//!
//! A frame this reader accepts is one the buffered reader accepts, with
//! the same fields (the tests check that on many frames, odd ones
//! included): every value, unknown keys' included, goes through the same
//! JSON number and string checks; anything unusual (not an object, no
//! `"type":"msg"`, a field twice, a wrong type) is left to the buffered
//! reader, which decides and words the error.
//!
//! [`head`] reads only the routing part of a msg frame (sender, receiver,
//! kind, borrowed where the JSON has no escapes), still checking all of
//! it, for the hub: it forwards the frame's bytes as they came.
//!
//! Uses serde and serde_json only.

use std::borrow::Cow;
use std::fmt;
use std::marker::PhantomData;

use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};

/// The fields of a msg frame; `S` holds the strings, `D` the data.
pub struct Fields<S, D> {
    pub from: S,
    pub to: Option<S>,
    pub kind: S,
    pub data: D,
    pub time: i64,
}

/// The routing part of a msg frame.
pub type Head<'a> = Fields<Text<'a>, Checked>;

/// A JSON string, borrowed from the frame when it has no escapes.
pub struct Text<'a>(pub Cow<'a, str>);

/// Any JSON value, checked as a [`serde_json::Value`] would be, not kept.
#[derive(Default)]
pub struct Checked;

/// Reads a msg frame into its fields; `None` when the body is not a plain
/// msg frame (the buffered reader then decides what it is).
pub fn read<'a, S, D>(body: &'a [u8]) -> Option<Fields<S, D>>
where
    S: Deserialize<'a>,
    D: Deserialize<'a> + Default,
{
    // An object only: serde also reads a struct from an array, in an order
    // of its own.
    let first = body.iter().find(|b| !matches!(b, b' ' | b'\n' | b'\r' | b'\t'))?;
    if *first != b'{' {
        return None;
    }
    let mut de = serde_json::Deserializer::from_slice(body);
    let fields = de.deserialize_map(FieldsVisitor(PhantomData)).ok()?;
    de.end().ok()?;
    Some(fields)
}

/// The routing part of a msg frame (see the module comment).
pub fn head(body: &[u8]) -> Option<Head<'_>> {
    read(body)
}

enum Key {
    Type,
    From,
    To,
    Kind,
    Data,
    Time,
    Other,
}

impl<'de> Deserialize<'de> for Key {
    fn deserialize<De: Deserializer<'de>>(d: De) -> Result<Self, De::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Key;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a field name")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Key, E> {
                Ok(match v {
                    "type" => Key::Type,
                    "from" => Key::From,
                    "to" => Key::To,
                    "kind" => Key::Kind,
                    "data" => Key::Data,
                    "time" => Key::Time,
                    _ => Key::Other,
                })
            }
        }
        d.deserialize_identifier(V)
    }
}

/// The `type` of a msg frame: exactly the string `msg`.
struct MsgTag;

impl<'de> Deserialize<'de> for MsgTag {
    fn deserialize<De: Deserializer<'de>>(d: De) -> Result<Self, De::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = MsgTag;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"msg\"")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<MsgTag, E> {
                if v == "msg" {
                    Ok(MsgTag)
                } else {
                    Err(E::custom("not a msg frame"))
                }
            }
        }
        d.deserialize_str(V)
    }
}

impl<'de> Deserialize<'de> for Text<'de> {
    fn deserialize<De: Deserializer<'de>>(d: De) -> Result<Self, De::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Text<'de>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a string")
            }
            fn visit_borrowed_str<E: de::Error>(self, v: &'de str) -> Result<Text<'de>, E> {
                Ok(Text(Cow::Borrowed(v)))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Text<'de>, E> {
                Ok(Text(Cow::Owned(v.to_string())))
            }
            fn visit_string<E: de::Error>(self, v: String) -> Result<Text<'de>, E> {
                Ok(Text(Cow::Owned(v)))
            }
        }
        d.deserialize_string(V)
    }
}

impl<'de> Deserialize<'de> for Checked {
    fn deserialize<De: Deserializer<'de>>(d: De) -> Result<Self, De::Error> {
        // Every kind of value is welcome; what matters is that the JSON
        // reader parses it all (numbers in range, strings valid), as it
        // does for a `Value` or for the buffered reader.
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Checked;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("any JSON value")
            }
            fn visit_bool<E: de::Error>(self, _: bool) -> Result<Checked, E> {
                Ok(Checked)
            }
            fn visit_i64<E: de::Error>(self, _: i64) -> Result<Checked, E> {
                Ok(Checked)
            }
            fn visit_u64<E: de::Error>(self, _: u64) -> Result<Checked, E> {
                Ok(Checked)
            }
            fn visit_f64<E: de::Error>(self, _: f64) -> Result<Checked, E> {
                Ok(Checked)
            }
            fn visit_str<E: de::Error>(self, _: &str) -> Result<Checked, E> {
                Ok(Checked)
            }
            fn visit_unit<E: de::Error>(self) -> Result<Checked, E> {
                Ok(Checked)
            }
            fn visit_none<E: de::Error>(self) -> Result<Checked, E> {
                Ok(Checked)
            }
            fn visit_some<De2: Deserializer<'de>>(self, d: De2) -> Result<Checked, De2::Error> {
                Checked::deserialize(d)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Checked, A::Error> {
                while seq.next_element::<Checked>()?.is_some() {}
                Ok(Checked)
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Checked, A::Error> {
                while map.next_entry::<Checked, Checked>()?.is_some() {}
                Ok(Checked)
            }
        }
        d.deserialize_any(V)
    }
}

struct FieldsVisitor<S, D>(PhantomData<(S, D)>);

impl<'de, S, D> Visitor<'de> for FieldsVisitor<S, D>
where
    S: Deserialize<'de>,
    D: Deserialize<'de> + Default,
{
    type Value = Fields<S, D>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a msg frame")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut tag = false;
        let mut from = None;
        let mut to: Option<Option<S>> = None;
        let mut kind = None;
        let mut data = None;
        let mut time = None;
        fn twice<E: de::Error>(name: &'static str) -> E {
            E::duplicate_field(name)
        }
        while let Some(key) = map.next_key::<Key>()? {
            match key {
                Key::Type if tag => return Err(twice("type")),
                Key::Type => {
                    map.next_value::<MsgTag>()?;
                    tag = true;
                }
                Key::From if from.is_some() => return Err(twice("from")),
                Key::From => from = Some(map.next_value::<S>()?),
                Key::To if to.is_some() => return Err(twice("to")),
                Key::To => to = Some(map.next_value::<Option<S>>()?),
                Key::Kind if kind.is_some() => return Err(twice("kind")),
                Key::Kind => kind = Some(map.next_value::<S>()?),
                Key::Data if data.is_some() => return Err(twice("data")),
                Key::Data => data = Some(map.next_value::<D>()?),
                Key::Time if time.is_some() => return Err(twice("time")),
                Key::Time => time = Some(map.next_value::<i64>()?),
                Key::Other => {
                    map.next_value::<Checked>()?;
                }
            }
        }
        if !tag {
            return Err(de::Error::missing_field("type"));
        }
        Ok(Fields {
            from: from.ok_or_else(|| de::Error::missing_field("from"))?,
            to: to.flatten(),
            kind: kind.ok_or_else(|| de::Error::missing_field("kind"))?,
            data: data.unwrap_or_default(),
            time: time.unwrap_or(0),
        })
    }
}
