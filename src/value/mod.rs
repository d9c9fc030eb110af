//! Run-time values and how they print.
//!
//! Lists and maps are shared by reference (`Rc<RefCell<..>>`), maps keep
//! insertion order. Equality is in `eq.rs`, ordering in `order.rs`,
//! printing in `print.rs` (as docs/language.md says: strings raw at the top
//! level and quoted inside lists and maps, floats always with a decimal
//! point); all three walk nested values with an explicit stack, as dropping
//! does here.

use std::cell::RefCell;
use std::fmt;
use std::rc::Rc;

use indexmap::IndexMap;

pub mod cycles;
mod eq;
pub mod error;
pub mod ops;
#[cfg(test)]
mod ops_tests;
pub mod order;
mod print;

use crate::sig::NativeSig;
pub use print::format_float;

pub type List = Rc<RefCell<Vec<Value>>>;
/// A map's entries, in insertion order, hashed with a fast fixed-seed
/// hasher (the order never depends on the hash).
pub type MapData = IndexMap<Key, Value, foldhash::fast::FixedState>;
pub type Map = Rc<RefCell<MapData>>;

/// A function value: its compiled body and the variables it captured.
#[derive(Debug)]
pub struct Closure {
    /// The function's name as written at its definition.
    pub name: Text,
    /// The compiled function, an index into the VM's function table.
    pub func: u32,
    /// The cells of the variables it captured.
    pub upvals: Box<[Rc<RefCell<Value>>]>,
}

// The tag is a whole word so that every payload starts at offset 8:
// moving a value then copies two words, never the odd bytes a one-byte
// tag and a `bool` payload would leave between them (copies like those
// defeat store-to-load forwarding on every value a call returns).
#[derive(Clone, Debug, Default)]
#[repr(u64)]
pub enum Value {
    #[default]
    Nil,
    Bool(bool),
    Int(i64),
    Float(f64),
    // The variants without heap ownership come first, so that telling
    // them from the others is one comparison of the tag.
    /// A native function, by its signature (the function is found by its
    /// id: `native::Natives`).
    Native(&'static NativeSig),
    Str(Text),
    List(List),
    Map(Map),
    Func(Rc<Closure>),
}

// Registers are copied all the time: a value is two words, and stays so.
const _: () = assert!(std::mem::size_of::<Value>() == 16);

/// A map key: the hashable values.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Key {
    Bool(bool),
    Int(i64),
    Str(Text),
}

/// An immutable shared string one pointer wide, so that a [`Value`] is 16
/// bytes (a fat `Rc<str>` would make it 24). A short string (up to
/// [`Text::SMALL`] bytes, most of what programs build: words, numbers,
/// the pieces of a `split`) is kept inside the shared block itself, so it
/// takes one allocation; a longer one has a block of its own. It knows
/// whether it is all ASCII (found once, when it is made), so that indexing
/// and `len` of an ASCII string take constant time.
#[derive(Clone, Default)]
pub struct Text(Rc<TextBox>);

enum TextBox {
    /// The first `len` bytes of `buf`, copied from a `str`.
    Small {
        ascii: bool,
        len: u8,
        buf: [u8; Text::SMALL],
    },
    Large {
        ascii: bool,
        s: Box<str>,
    },
}

// The shared block is the two counts and 24 bytes: a 40-byte allocation.
const _: () = assert!(std::mem::size_of::<TextBox>() == 24);

impl Default for TextBox {
    fn default() -> TextBox {
        TextBox::Small {
            ascii: true,
            len: 0,
            buf: [0; Text::SMALL],
        }
    }
}

impl TextBox {
    /// `s` kept inline, if it is short enough.
    #[inline]
    fn small(parts: &[&str]) -> Option<TextBox> {
        let len: usize = parts.iter().map(|p| p.len()).sum();
        if len > Text::SMALL {
            return None;
        }
        let mut buf = [0; Text::SMALL];
        let mut at = 0;
        for p in parts {
            if let Some(dst) = buf.get_mut(at..at + p.len()) {
                dst.copy_from_slice(p.as_bytes());
            }
            at += p.len();
        }
        Some(TextBox::Small {
            ascii: parts.iter().all(|p| p.is_ascii()),
            len: len as u8,
            buf,
        })
    }

    fn large(s: Box<str>) -> TextBox {
        TextBox::Large {
            ascii: s.is_ascii(),
            s,
        }
    }
}

impl Text {
    /// The longest string kept inside its shared block.
    pub const SMALL: usize = 21;

    /// `a` followed by `b`, made in place when it is short.
    pub fn concat(a: &str, b: &str) -> Text {
        match TextBox::small(&[a, b]) {
            Some(t) => Text(Rc::new(t)),
            None => {
                let mut s = String::with_capacity(a.len() + b.len());
                s.push_str(a);
                s.push_str(b);
                Text(Rc::new(TextBox::large(s.into_boxed_str())))
            }
        }
    }

    /// Whether every character is ASCII (one byte each).
    #[inline]
    pub fn is_ascii(&self) -> bool {
        match &*self.0 {
            TextBox::Small { ascii, .. } | TextBox::Large { ascii, .. } => *ascii,
        }
    }

    /// The number of characters.
    pub fn char_count(&self) -> usize {
        if self.is_ascii() {
            self.len()
        } else {
            self.chars().count()
        }
    }

    /// Character `i` (counted from 0).
    pub fn char_at(&self, i: usize) -> Option<char> {
        if self.is_ascii() {
            self.as_bytes().get(i).map(|&b| char::from(b))
        } else {
            self.chars().nth(i)
        }
    }
}

impl PartialEq for Text {
    fn eq(&self, other: &Text) -> bool {
        **self == **other
    }
}

impl Eq for Text {}

impl std::hash::Hash for Text {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        (**self).hash(h)
    }
}

impl PartialOrd for Text {
    fn partial_cmp(&self, other: &Text) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Text {
    fn cmp(&self, other: &Text) -> std::cmp::Ordering {
        (**self).cmp(&**other)
    }
}

impl std::ops::Deref for Text {
    type Target = str;
    #[inline]
    fn deref(&self) -> &str {
        match &*self.0 {
            TextBox::Small { len, buf, .. } => {
                let bytes = buf.get(..*len as usize).unwrap_or_default();
                // SAFETY: the bytes of a small string are copied from
                // whole `str`s (`TextBox::small`), so they are UTF-8.
                unsafe { std::str::from_utf8_unchecked(bytes) }
            }
            TextBox::Large { s, .. } => s,
        }
    }
}

impl AsRef<str> for Text {
    fn as_ref(&self) -> &str {
        self
    }
}

impl std::borrow::Borrow<str> for Text {
    fn borrow(&self) -> &str {
        self
    }
}

impl From<&str> for Text {
    fn from(s: &str) -> Text {
        Text(Rc::new(
            TextBox::small(&[s]).unwrap_or_else(|| TextBox::large(Box::from(s))),
        ))
    }
}

impl From<String> for Text {
    fn from(s: String) -> Text {
        Text(Rc::new(match TextBox::small(&[&s]) {
            Some(t) => t,
            None => TextBox::large(s.into_boxed_str()),
        }))
    }
}

impl From<&String> for Text {
    fn from(s: &String) -> Text {
        Text::from(s.as_str())
    }
}

impl From<Rc<str>> for Text {
    fn from(s: Rc<str>) -> Text {
        Text::from(&*s)
    }
}

impl fmt::Display for Text {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self)
    }
}

impl fmt::Debug for Text {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(&**self, f)
    }
}

impl Key {
    pub fn from_value(v: &Value) -> Option<Key> {
        match v {
            Value::Bool(b) => Some(Key::Bool(*b)),
            Value::Int(n) => Some(Key::Int(*n)),
            Value::Str(s) => Some(Key::Str(s.clone())),
            _ => None,
        }
    }

    pub fn to_value(&self) -> Value {
        match self {
            Key::Bool(b) => Value::Bool(*b),
            Key::Int(n) => Value::Int(*n),
            Key::Str(s) => Value::Str(s.clone()),
        }
    }

    pub fn str(s: &str) -> Key {
        Key::Str(Text::from(s))
    }
}

impl Value {
    /// Whether the value owns nothing on the heap (nil, bools, numbers,
    /// builtins): overwriting it needs no drop.
    #[inline(always)]
    pub fn is_scalar(&self) -> bool {
        matches!(
            self,
            Value::Nil | Value::Bool(_) | Value::Int(_) | Value::Float(_) | Value::Native(_)
        )
    }

    /// Stores `v` in `slot`, skipping the drop of a scalar it replaces (the
    /// drop glue of a value is a call; registers are overwritten all the
    /// time and mostly hold numbers).
    #[inline(always)]
    pub fn put(slot: &mut Value, v: Value) {
        if slot.is_scalar() {
            std::mem::forget(std::mem::replace(slot, v));
        } else {
            *slot = v;
        }
    }

    pub fn str(s: &str) -> Value {
        Value::Str(Text::from(s))
    }

    pub fn list(items: Vec<Value>) -> Value {
        Value::List(cycles::new_list(items))
    }

    /// A map value from entries built with any hasher.
    pub fn map<S>(entries: IndexMap<Key, Value, S>) -> Value {
        Value::Map(cycles::new_map(entries.into_iter().collect()))
    }

    /// A map value from ready-made entries.
    pub fn map_data(entries: MapData) -> Value {
        Value::Map(cycles::new_map(entries))
    }

    /// A function value of `closure` (registered with the cycle
    /// collector, as every list, map and captured cell is).
    pub fn closure(closure: Closure) -> Value {
        Value::Func(cycles::new_closure(closure))
    }

    /// The name `type(v)` returns.
    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Nil => "nil",
            Value::Bool(_) => "bool",
            Value::Int(_) => "int",
            Value::Float(_) => "float",
            Value::Str(_) => "string",
            Value::List(_) => "list",
            Value::Map(_) => "map",
            Value::Func(_) | Value::Native(_) => "function",
        }
    }

    /// The type name with its article, for messages: "an int", "a list".
    pub fn a_type_name(&self) -> String {
        let t = self.type_name();
        let article = if t.starts_with(['a', 'e', 'i', 'o', 'u']) {
            "an"
        } else {
            "a"
        };
        format!("{article} {t}")
    }

    /// Truthiness: `false`, `nil`, zero, and empty strings, lists and maps
    /// are false; everything else is true (as in Python).
    pub fn truthy(&self) -> bool {
        match self {
            Value::Nil => false,
            Value::Bool(b) => *b,
            Value::Int(n) => *n != 0,
            Value::Float(x) => *x != 0.0,
            Value::Str(s) => !s.is_empty(),
            Value::List(l) => !l.borrow().is_empty(),
            Value::Map(m) => !m.borrow().is_empty(),
            Value::Func(_) | Value::Native(_) => true,
        }
    }

    pub fn is_callable(&self) -> bool {
        matches!(self, Value::Func(_) | Value::Native(_))
    }

    /// Structural equality (`eq.rs`): numbers compare by value across int
    /// and float, lists and maps by contents at any depth.
    pub fn equals(&self, other: &Value) -> bool {
        eq::equals(self, other)
    }

    /// The text `print` shows for this value at the top level.
    pub fn display(&self) -> String {
        let mut s = String::new();
        print::write_value(&mut s, self, false);
        s
    }

    /// The text shown inside a list or map (strings quoted).
    pub fn repr(&self) -> String {
        let mut s = String::new();
        print::write_value(&mut s, self, true);
        s
    }
}

impl PartialEq for Value {
    fn eq(&self, other: &Value) -> bool {
        self.equals(other)
    }
}

/// Dropping a value takes nested lists, maps and closures (their captured
/// cells) apart in a
/// loop: a list nested a million deep (`x = [x]` in a loop) would otherwise
/// be freed by a recursion a million levels deep and overflow the stack.
impl Drop for Value {
    #[inline]
    fn drop(&mut self) {
        // Only the last owner of a container takes it apart; releasing a
        // shared one is the reference count's decrement alone.
        if sole_container(self) {
            drop_container(self);
        }
    }
}

#[inline(never)]
fn drop_container(v: &mut Value) {
    {
        let this = v;
        if !sole_container(this) {
            return;
        }
        let mut pending: Vec<Value> = Vec::new();
        take_nested(this, &mut pending);
        while let Some(mut v) = pending.pop() {
            take_nested(&mut v, &mut pending);
            // `v` holds no containers any more: dropping it is shallow.
        }
    }
}

/// A list, map or function that this value is the last owner of
/// (dropping it frees what it holds).
#[inline(always)]
fn sole_container(v: &Value) -> bool {
    match v {
        Value::List(l) => Rc::strong_count(l) == 1,
        Value::Map(m) => Rc::strong_count(m) == 1,
        Value::Func(f) => Rc::strong_count(f) == 1,
        _ => false,
    }
}

/// Moves the containers that `v` alone owns out of it (to `out`), leaving
/// `nil` in their place.
fn take_nested(v: &mut Value, out: &mut Vec<Value>) {
    // Every item is taken out: a shared one is only released (another
    // owner keeps it, so nothing is freed), which may leave a later item
    // the last owner (`[l, l]`), so that one is taken apart here too
    // instead of by a recursive drop.
    let mut take = |x: &mut Value| {
        if sole_container(x) {
            out.push(std::mem::take(x));
        } else if matches!(x, Value::List(_) | Value::Map(_) | Value::Func(_)) {
            drop(std::mem::take(x));
        }
    };
    match v {
        Value::List(l) if Rc::strong_count(l) == 1 => {
            if let Ok(mut items) = l.try_borrow_mut() {
                items.iter_mut().for_each(take);
            }
        }
        Value::Map(m) if Rc::strong_count(m) == 1 => {
            if let Ok(mut entries) = m.try_borrow_mut() {
                entries.values_mut().for_each(take);
            }
        }
        // Not `Rc::get_mut`: the cycle collector's registry holds a weak
        // reference to every closure.
        Value::Func(f) if Rc::strong_count(f) == 1 => {
            for cell in f.upvals.iter() {
                if Rc::strong_count(cell) == 1 {
                    if let Ok(mut inner) = cell.try_borrow_mut() {
                        take(&mut inner);
                    }
                }
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn print_format() {
        assert_eq!(Value::Float(2.0).display(), "2.0");
        assert_eq!(Value::Float(2.5).display(), "2.5");
        assert_eq!(Value::Float(1e20).display(), "1.0e20");
        assert_eq!(Value::str("a").display(), "a");
        let l = Value::list(vec![
            Value::Int(1),
            Value::str("a"),
            Value::list(vec![Value::Bool(true)]),
        ]);
        assert_eq!(l.display(), "[1, \"a\", [true]]");
        let mut m = IndexMap::new();
        m.insert(Key::str("k"), Value::Float(1.5));
        assert_eq!(Value::map(m).display(), "{\"k\": 1.5}");
    }

    #[test]
    fn texts_short_and_long_keep_their_characters() {
        let short = "x".repeat(Text::SMALL);
        let long = "y".repeat(Text::SMALL + 1);
        for s in [
            "",
            "a",
            "héllo",
            short.as_str(),
            long.as_str(),
            "日本語のテキストはとても長い",
        ] {
            let t = Text::from(s);
            assert_eq!(&*t, s);
            assert_eq!(t.is_ascii(), s.is_ascii());
            assert_eq!(t.char_count(), s.chars().count());
            assert_eq!(&*Text::from(s.to_string()), s);
        }
        assert_eq!(&*Text::default(), "");
        assert!(matches!(*Text::from(short.as_str()).0, TextBox::Small { .. }));
        assert!(matches!(*Text::from(long.as_str()).0, TextBox::Large { .. }));
        // A concatenation fills the inline bytes up to the limit, then
        // takes a block of its own.
        let (a, b) = short.split_at(10);
        let t = Text::concat(a, b);
        assert_eq!(&*t, short);
        assert!(matches!(*t.0, TextBox::Small { .. }));
        let t = Text::concat(&short, "é");
        assert_eq!(&*t, format!("{short}é"));
        assert!(!t.is_ascii());
        assert_eq!(t.char_at(Text::SMALL), Some('é'));
    }

    #[test]
    fn dropping_a_deeply_shared_list_does_not_recurse() {
        // `l = [l, l]` a million times: each list holds its child twice.
        let mut l = Value::list(Vec::new());
        for _ in 0..1_000_000 {
            l = Value::list(vec![l.clone(), l]);
        }
        drop(l);
    }

    #[test]
    fn dropping_deeply_nested_values_does_not_recurse() {
        // Far deeper than the test thread's stack allows for a recursive drop.
        let mut list = Value::list(Vec::new());
        let mut map = Value::map(IndexMap::new());
        let mut cell = Value::Nil;
        for _ in 0..1_000_000 {
            list = Value::list(vec![Value::Int(1), list]);
            let mut m = IndexMap::new();
            m.insert(Key::str("next"), map);
            map = Value::map(m);
            cell = Value::Func(Rc::new(Closure {
                name: Text::from("f"),
                func: 0,
                upvals: Box::new([Rc::new(RefCell::new(cell))]),
            }));
        }
        let shared = match &list {
            Value::List(l) => l.borrow()[1].clone(),
            _ => Value::Nil,
        };
        drop(list);
        drop(map);
        drop(cell);
        // What another owner still holds is intact.
        assert!(matches!(&shared, Value::List(l) if l.borrow().len() == 2));
    }
}
