//! Reading one `<msg>` frame into a light element tree, with the
//! token-level rules of the Robix lexer (docs/nexus.md, "Framing"): a token is a run
//! of letters, digits and `_` (which may start with `-` or `+`) or one
//! punctuation character; blanks between tokens are skipped; attribute
//! values are raw up to the next `"`; text is raw up to the next `<`.
//! Entities are decoded (unknown ones are error 516).
//!
//! Positions are Java character offsets (UTF-16 units) from the `<` of
//! `<msg`, as in the Nexus's `ermp`. The typed layers ([`super::client_msg`],
//! [`super::server_msg`]) check element and attribute names and order with
//! the helpers here. Nesting is capped at [`crate::nexus::MAX_DEPTH`], so hostile
//! frames cannot exhaust the stack.

use super::escape;
use crate::rascal::codes;
use crate::rascal::javastr::len16;

/// A protocol error: code, position (`ermp`, -1 when none) and token.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ProtoError {
    pub code: i64,
    pub pos: i64,
    pub token: Option<String>,
}

impl ProtoError {
    pub fn new(code: i64, pos: usize, token: impl Into<String>) -> ProtoError {
        ProtoError {
            code,
            pos: pos as i64,
            token: Some(token.into()),
        }
    }

    /// `errMsg` for a reply.
    pub fn message(&self) -> String {
        codes::reply_text(self.code, self.token.as_deref())
    }
}

/// A frame that did not parse, with the request id if its `<msg>` tag was
/// read far enough to have one.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MsgError {
    pub id: Option<i64>,
    pub error: ProtoError,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Attr {
    pub name: String,
    /// Position of the name.
    pub pos: usize,
    /// Decoded value.
    pub value: String,
    /// Position of the closing quote.
    pub end: usize,
    /// Where the Nexus says a malformed value is (`ermp` of a bad number):
    /// the first character of the value, or 0 when the value is empty or
    /// holds an entity (the real parser loses the position then).
    pub value_pos: usize,
}

#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Elem {
    pub name: String,
    /// Position of the name token.
    pub pos: usize,
    pub attrs: Vec<Attr>,
    pub children: Vec<Elem>,
    /// Decoded text, all pieces joined (blanks between children included).
    pub text: String,
    /// Position where the text starts.
    pub text_pos: usize,
    /// Position of the `>` ending the start tag (or of the `/` of `/>`).
    pub tag_end: usize,
    /// Position of the element's last `>`.
    pub end: usize,
}

struct Lex<'a> {
    s: &'a str,
    i: usize,
    pos: usize,
}

fn is_blank(c: char) -> bool {
    matches!(c, ' ' | '\t' | '\r' | '\n')
}

fn is_name(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

impl<'a> Lex<'a> {
    fn peek(&self) -> Option<char> {
        self.s[self.i..].chars().next()
    }

    fn bump(&mut self) -> Option<char> {
        let c = self.peek()?;
        self.i += c.len_utf8();
        self.pos += c.len_utf16();
        Some(c)
    }

    fn skip_blanks(&mut self) {
        while self.peek().is_some_and(is_blank) {
            self.bump();
        }
    }

    /// The next token, after blanks: (text, position). Empty at the end.
    fn token(&mut self) -> (&'a str, usize) {
        self.skip_blanks();
        let (start, pos) = (self.i, self.pos);
        let Some(c) = self.bump() else {
            return ("", pos);
        };
        let signed = (c == '-' || c == '+') && self.peek().is_some_and(is_name);
        if is_name(c) || signed {
            while self.peek().is_some_and(is_name) {
                self.bump();
            }
        }
        (&self.s[start..self.i], pos)
    }

    /// Raw text up to (not including) `stop`; `None` at the end of input.
    fn raw_until(&mut self, stop: char) -> Option<(&'a str, usize)> {
        let rest = &self.s[self.i..];
        let n = rest.find(stop)?;
        let text = &rest[..n];
        let pos = self.pos;
        self.i += n;
        self.pos += len16(text);
        Some((text, pos))
    }

    fn expect(&mut self, sym: &str) -> Result<usize, ProtoError> {
        let (t, pos) = self.token();
        if t == sym {
            Ok(pos)
        } else {
            Err(ProtoError::new(codes::SYMBOL_EXPECTED, pos, sym))
        }
    }
}

fn decode(raw: &str) -> Result<String, ProtoError> {
    escape::decode(raw)
        // The Nexus gives no position for a bad entity (`ermp="-1"`).
        .map_err(|(_, ent)| ProtoError {
            code: codes::UNKNOWN_ENTITY,
            pos: -1,
            token: Some(ent),
        })
}

/// Parses one frame (as cut by [`super::frame::Framer`]).
pub fn parse_frame(frame: &str) -> Result<Elem, MsgError> {
    let mut lx = Lex {
        s: frame,
        i: 0,
        pos: 0,
    };
    let mut id = None;
    let err = |id: Option<i64>| move |error: ProtoError| MsgError { id, error };
    lx.expect("<").map_err(err(None))?;
    let (name, pos) = lx.token();
    if name != "msg" {
        return Err(MsgError {
            id: None,
            error: ProtoError::new(codes::LITERAL_EXPECTED, pos, "msg"),
        });
    }
    let mut root = Elem {
        name: name.to_string(),
        pos,
        ..Elem::default()
    };
    let self_closing = start_tag_rest(&mut lx, &mut root).map_err(err(None))?;
    if let Some(a) = root.attrs.first() {
        if a.name == "id" {
            id = crate::rascal::javastr::parse_int(&a.value);
        }
    }
    if !self_closing {
        content(&mut lx, &mut root, 1).map_err(err(id))?;
    }
    Ok(root)
}

/// Reads attributes up to `>` or `/>`; returns whether it was `/>`.
fn start_tag_rest(lx: &mut Lex<'_>, e: &mut Elem) -> Result<bool, ProtoError> {
    loop {
        let (t, pos) = lx.token();
        match t {
            ">" => {
                e.tag_end = pos;
                e.end = pos;
                return Ok(false);
            }
            "/" => {
                e.tag_end = pos;
                e.end = lx.expect(">")?;
                return Ok(true);
            }
            "" => return Err(ProtoError::new(codes::SYMBOL_EXPECTED, pos, ">")),
            _ if t.starts_with(|c: char| is_name(c)) => {
                lx.expect("=")?;
                lx.expect("\"")?;
                let Some((raw, vpos)) = lx.raw_until('"') else {
                    return Err(ProtoError::new(codes::SYMBOL_EXPECTED, lx.pos, "\""));
                };
                let end = lx.pos;
                lx.bump();
                let value_pos = if raw.is_empty() || raw.contains('&') {
                    0
                } else {
                    vpos
                };
                let attr = Attr {
                    name: t.to_string(),
                    pos,
                    value: decode(raw)?,
                    end,
                    value_pos,
                };
                e.attrs.push(attr);
            }
            _ => return Err(ProtoError::new(codes::SYMBOL_EXPECTED, pos, ">")),
        }
    }
}

/// Reads content up to and including the end tag of `e`.
fn content(lx: &mut Lex<'_>, e: &mut Elem, depth: usize) -> Result<(), ProtoError> {
    e.text_pos = lx.pos;
    loop {
        let Some((raw, tpos)) = lx.raw_until('<') else {
            return Err(ProtoError::new(codes::SYMBOL_EXPECTED, lx.pos, "<"));
        };
        if !raw.is_empty() {
            if e.text.is_empty() {
                e.text_pos = tpos;
            }
            e.text.push_str(&decode(raw)?);
        }
        lx.bump(); // '<'
        lx.skip_blanks();
        if lx.peek() == Some('/') {
            lx.bump();
            let (name, pos) = lx.token();
            if name != e.name {
                return Err(ProtoError::new(codes::LITERAL_EXPECTED, pos, e.name.clone()));
            }
            e.end = lx.expect(">")?;
            return Ok(());
        }
        let (name, pos) = lx.token();
        if name.is_empty() || !name.starts_with(|c: char| is_name(c)) {
            return Err(ProtoError::new(codes::UNEXPECTED_ELEMENT, pos, name));
        }
        if depth >= crate::nexus::MAX_DEPTH {
            return Err(ProtoError::new(codes::UNEXPECTED_ELEMENT, pos, name));
        }
        let mut child = Elem {
            name: name.to_string(),
            pos,
            ..Elem::default()
        };
        if !start_tag_rest(lx, &mut child)? {
            content(lx, &mut child, depth + 1)?;
        }
        e.children.push(child);
    }
}

/// The request id of a frame's `<msg id="N"` start, if its first bytes
/// show one (used for frames too large to read whole).
pub fn peek_id(head: &str) -> Option<i64> {
    let mut lx = Lex {
        s: head,
        i: 0,
        pos: 0,
    };
    if lx.token().0 != "<"
        || lx.token().0 != "msg"
        || lx.token().0 != "id"
        || lx.token().0 != "="
        || lx.token().0 != "\""
    {
        return None;
    }
    let (raw, _) = lx.raw_until('"')?;
    crate::rascal::javastr::parse_int(raw)
}

/// Blanks of the Robix lexer (space, tab, CR, LF).
pub fn is_lexer_blank(s: &str) -> bool {
    s.chars().all(is_blank)
}

impl Elem {
    /// The attributes in exactly the order given (`true` = required).
    /// A missing or misplaced attribute is 500 (literal expected, token =
    /// the expected name); an extra one is 501 (`>` expected).
    pub fn attrs_in_order<const N: usize>(
        &self,
        spec: &[(&str, bool); N],
    ) -> Result<[Option<&Attr>; N], ProtoError> {
        let mut out = [None; N];
        let mut rest = self.attrs.iter().peekable();
        for (slot, &(name, required)) in out.iter_mut().zip(spec) {
            match rest.peek() {
                Some(a) if a.name == name => *slot = rest.next(),
                _ if !required => {}
                Some(a) => return Err(ProtoError::new(codes::LITERAL_EXPECTED, a.pos, name)),
                None => return Err(ProtoError::new(codes::LITERAL_EXPECTED, self.tag_end, name)),
            }
        }
        if let Some(a) = rest.next() {
            return Err(ProtoError::new(codes::SYMBOL_EXPECTED, a.pos, ">"));
        }
        Ok(out)
    }

    /// Required attributes only, in order; their values.
    pub fn required<const N: usize>(&self, names: &[&str; N]) -> Result<[&Attr; N], ProtoError> {
        let found: Vec<&Attr> = self
            .attrs_in_order(&names.map(|n| (n, true)))?
            .into_iter()
            .flatten()
            .collect();
        // `attrs_in_order` refuses a missing required attribute, so all N
        // are there; a shorter list would be the same refusal.
        found.try_into().map_err(|_| {
            let first = names.first().copied().unwrap_or_default();
            ProtoError::new(codes::LITERAL_EXPECTED, self.tag_end, first)
        })
    }

    /// No attributes at all.
    pub fn no_attrs(&self) -> Result<(), ProtoError> {
        self.attrs_in_order(&[]).map(|_| ())
    }

    /// Element-only content: any text must be blanks.
    pub fn no_text(&self) -> Result<(), ProtoError> {
        if is_lexer_blank(&self.text) {
            Ok(())
        } else {
            let skipped = self.text.len() - self.text.trim_start_matches(is_blank).len();
            let pos = self.text_pos + len16(&self.text[..skipped]);
            Err(ProtoError::new(codes::SYMBOL_EXPECTED, pos, "<"))
        }
    }

    /// Text-only content.
    pub fn leaf_text(&self) -> Result<&str, ProtoError> {
        match self.children.first() {
            Some(c) => Err(ProtoError::new(codes::UNEXPECTED_ELEMENT, c.pos, c.name.clone())),
            None => Ok(&self.text),
        }
    }

    /// An empty element (`<x/>` or `<x></x>`, blanks allowed) with no attributes.
    pub fn empty(&self) -> Result<(), ProtoError> {
        self.no_attrs()?;
        self.no_text()?;
        match self.children.first() {
            Some(c) => Err(ProtoError::new(codes::UNEXPECTED_ELEMENT, c.pos, c.name.clone())),
            None => Ok(()),
        }
    }

    /// Walks the children in order (see [`Children`]).
    pub fn kids(&self) -> Result<Children<'_>, ProtoError> {
        self.no_text()?;
        Ok(Children { e: self, i: 0 })
    }

    pub fn unexpected(&self) -> ProtoError {
        ProtoError::new(codes::UNEXPECTED_ELEMENT, self.pos, self.name.clone())
    }
}

/// Children of an element taken in a fixed order.
pub struct Children<'a> {
    e: &'a Elem,
    i: usize,
}

impl<'a> Children<'a> {
    /// The next child if it is called `name`.
    pub fn opt(&mut self, name: &str) -> Option<&'a Elem> {
        let c = self.e.children.get(self.i).filter(|c| c.name == name)?;
        self.i += 1;
        Some(c)
    }

    /// The next child, which must be called `name`.
    pub fn req(&mut self, name: &str) -> Result<&'a Elem, ProtoError> {
        match self.e.children.get(self.i) {
            Some(c) if c.name == name => {
                self.i += 1;
                Ok(c)
            }
            Some(c) => Err(c.unexpected()),
            None => Err(ProtoError::new(codes::LITERAL_EXPECTED, self.e.end, name)),
        }
    }

    /// Every further child called `name`.
    pub fn many(&mut self, name: &str) -> Vec<&'a Elem> {
        let mut out = Vec::new();
        while let Some(c) = self.opt(name) {
            out.push(c);
        }
        out
    }

    /// The next child whatever its name.
    pub fn next_any(&mut self) -> Option<&'a Elem> {
        let c = self.e.children.get(self.i)?;
        self.i += 1;
        Some(c)
    }

    /// No children may be left.
    pub fn done(self) -> Result<(), ProtoError> {
        match self.e.children.get(self.i) {
            Some(c) => Err(c.unexpected()),
            None => Ok(()),
        }
    }
}

/// An integer attribute or text (`CommonUtil.parseInt`); 101 otherwise.
pub fn int_at(s: &str, pos: usize) -> Result<i64, ProtoError> {
    crate::rascal::javastr::parse_int(s).ok_or_else(|| ProtoError::new(codes::NUMBER_INVALID, pos, s))
}

/// A `long` attribute (ping times).
pub fn long_at(s: &str, pos: usize) -> Result<i64, ProtoError> {
    crate::rascal::javastr::parse_long(s).ok_or_else(|| ProtoError::new(codes::NUMBER_INVALID, pos, s))
}

/// The integer text of a leaf element.
pub fn leaf_int(e: &Elem) -> Result<i64, ProtoError> {
    let t = e.leaf_text()?;
    e.no_attrs()?;
    int_at(t.trim_matches(is_blank), e.text_pos)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_like_the_nexus() {
        let e = parse_frame("<msg id=\"20\"><rfPd podId=\"9\"/></msg>").unwrap();
        let rf = &e.children[0];
        assert_eq!(rf.name, "rfPd");
        assert_eq!(rf.attrs[0].end, 27);
        let e = parse_frame("<msg id=\"13\"><runQuickScript podId=\"1\" seq=\"6\" scriptName=\"q3\">move 1 to 1</runQuickScript></msg>").unwrap();
        assert_eq!(e.children[0].end, 90);
        assert_eq!(e.children[0].text, "move 1 to 1");
        let e = parse_frame("<msg id=\"5\"><bogus/></msg>").unwrap();
        assert_eq!(e.children[0].pos, 13);
    }

    #[test]
    fn raw_values_and_errors() {
        let e = parse_frame("<msg><openAck><nexus repName=\"a&amp;b <c>-0\"/></openAck></msg>").unwrap();
        assert_eq!(e.children[0].children[0].attrs[0].value, "a&b <c>-0");
        let err = parse_frame("<msg id=\"7\"><ping time=\"&x;\"/></msg>").unwrap_err();
        assert_eq!(err.id, Some(7));
        assert_eq!(err.error.code, 516);
        let err = parse_frame("<msg id=\"8\"><ping time=\"1\"/>").unwrap_err();
        assert_eq!(err.id, Some(8));
        let deep = format!("<msg>{}</msg>", "<a>".repeat(40));
        assert_eq!(parse_frame(&deep).unwrap_err().error.code, 124);
        assert!(parse_frame("< msg id = \"1\" >< / msg >").is_ok());
    }
}
