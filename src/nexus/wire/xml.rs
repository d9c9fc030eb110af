//! Writing the dialect: a tiny builder that produces exactly the bytes the
//! Robix software sends (no blanks, attributes in the order written,
//! asymmetric escaping from [`super::escape`]).

use std::fmt::Display;

use super::escape;

#[derive(Default)]
pub struct Xml {
    s: String,
}

impl Xml {
    pub fn new() -> Xml {
        Xml::default()
    }

    /// `<msg>` or `<msg id="N">`.
    pub fn msg(id: Option<i64>) -> Xml {
        let mut x = Xml::new();
        x.start("msg");
        if let Some(id) = id {
            x.attr("id", id);
        }
        x.gt();
        x
    }

    /// `<name` (attributes follow).
    pub fn start(&mut self, name: &str) -> &mut Self {
        self.s.push('<');
        self.s.push_str(name);
        self
    }

    pub fn attr(&mut self, name: &str, value: impl Display) -> &mut Self {
        self.s.push(' ');
        self.s.push_str(name);
        self.s.push_str("=\"");
        self.s.push_str(&escape::attr(&value.to_string()));
        self.s.push('"');
        self
    }

    pub fn opt_attr(&mut self, name: &str, value: Option<impl Display>) -> &mut Self {
        if let Some(v) = value {
            self.attr(name, v);
        }
        self
    }

    /// `>` ending a start tag.
    pub fn gt(&mut self) -> &mut Self {
        self.s.push('>');
        self
    }

    /// `/>` ending an empty element.
    pub fn empty(&mut self) -> &mut Self {
        self.s.push_str("/>");
        self
    }

    pub fn text(&mut self, t: &str) -> &mut Self {
        self.s.push_str(&escape::text(t));
        self
    }

    pub fn close(&mut self, name: &str) -> &mut Self {
        self.s.push_str("</");
        self.s.push_str(name);
        self.s.push('>');
        self
    }

    /// `<name>text</name>`.
    pub fn leaf(&mut self, name: &str, t: impl Display) -> &mut Self {
        self.start(name).gt().text(&t.to_string()).close(name)
    }

    /// `<name/>`.
    pub fn bare(&mut self, name: &str) -> &mut Self {
        self.start(name).empty()
    }

    /// Ends the `<msg>` and returns the text.
    pub fn finish(mut self) -> String {
        self.close("msg");
        self.s
    }
}
