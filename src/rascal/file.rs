//! Plain-Rascal files: which files are plain Rascal (`.rbx`, what
//! `rsx compile` writes, and `.rbxScript`, what the Robix Pod GUI saves),
//! and the script text inside a `.rbxScript`.
//!
//! A `.rbxScript` wraps the text in a small XML document:
//!
//! ```text
//! <!-- Robix Pod Script -->
//! <podScript version="1.0.0">
//!  <name>demo</name>
//!  <text>macro react
//! move 1 to 800 &amp; &lt;x>
//! end
//! react</text>
//! </podScript>
//! ```
//!
//! Read the way the Robix software reads it: an XML declaration
//! (`<?xml version="1.0" encoding="UTF-8"?>`) may come first, comments and
//! blanks between elements are skipped, the `version` attribute is
//! optional, `<name>` and `<text>` may come in any order (a later one
//! replaces an earlier one, a missing one is empty, but an empty element
//! `<text/>` is refused, as the Pod GUI refuses it), anything after
//! `</podScript>` is ignored; a byte order mark before it all makes the
//! file unreadable, as it does for the Pod GUI; inside
//! the text only `&amp; &lt; &gt; &quot; &apos;` are entities and every
//! other character, CR included, is kept. Any other element, entity or
//! construct makes the file unreadable. The older form the Pod GUI also
//! reads, a `java.beans` document (`<java>` … `<void property="text">
//! <string>TEXT</string>`), is read too.
//!
//! May use: nothing else of the crate.

use std::path::Path;

/// Whether `path` names a plain-Rascal file by its extension.
pub fn is_plain_path(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("rbx") || e.eq_ignore_ascii_case("rbxscript"))
}

/// Whether `path` is a Pod GUI script file (`.rbxScript`).
pub fn is_pod_script_path(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("rbxscript"))
}

/// A script read from a `.rbxScript` file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PodScript {
    pub name: String,
    pub text: String,
}

struct Cur<'a> {
    s: &'a str,
    i: usize,
}

impl<'a> Cur<'a> {
    fn rest(&self) -> &'a str {
        &self.s[self.i..]
    }

    fn blanks(&mut self) {
        let r = self.rest();
        self.i += r.len() - r.trim_start().len();
    }

    /// Skips blanks and `<!-- ... -->` comments.
    fn skip_misc(&mut self) -> Result<(), String> {
        loop {
            self.blanks();
            if !self.rest().starts_with("<!--") {
                return Ok(());
            }
            match self.rest().find("-->") {
                Some(n) => self.i += n + 3,
                None => return Err("a comment is not closed".into()),
            }
        }
    }

    fn eat(&mut self, lit: &str) -> bool {
        if self.rest().starts_with(lit) {
            self.i += lit.len();
            true
        } else {
            false
        }
    }

    fn name(&mut self) -> &'a str {
        let r = self.rest();
        let n = r
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.' || c == ':'))
            .unwrap_or(r.len());
        self.i += n;
        &r[..n]
    }

    /// Attributes up to the end of a start tag; `true` when it was `/>`.
    fn attrs(&mut self) -> Result<Vec<(String, String)>, String> {
        let mut out = Vec::new();
        loop {
            self.blanks();
            if self.eat(">") {
                return Ok(out);
            }
            let name = self.name().to_string();
            if name.is_empty() {
                return Err(format!("unexpected `{}` in a tag", first_char(self.rest())));
            }
            self.blanks();
            if !self.eat("=") {
                return Err(format!("attribute `{name}` has no value"));
            }
            self.blanks();
            if !self.eat("\"") {
                return Err(format!("the value of `{name}` is not quoted"));
            }
            let Some(n) = self.rest().find('"') else {
                return Err("the file ends inside a tag".into());
            };
            let v = decode(&self.rest()[..n], false)?;
            self.i += n + 1;
            out.push((name, v));
        }
    }

    /// Text up to `</tag>` (decoded); the cursor moves past the end tag.
    fn text_until_end(&mut self, tag: &str, numeric: bool) -> Result<String, String> {
        let Some(n) = self.rest().find('<') else {
            return Err("the file ends before the script does".into());
        };
        let raw = &self.rest()[..n];
        self.i += n;
        let close = format!("</{tag}");
        if !self.eat(&close) {
            return Err(format!("unexpected `<` inside <{tag}>"));
        }
        self.blanks();
        if !self.eat(">") {
            return Err(format!("</{tag} is not closed"));
        }
        decode(raw, numeric)
    }
}

fn first_char(s: &str) -> String {
    s.chars()
        .next()
        .map_or_else(|| "end of file".to_string(), String::from)
}

/// Decodes the five XML entities (and, for the `java.beans` form,
/// numeric character references).
fn decode(raw: &str, numeric: bool) -> Result<String, String> {
    let mut out = String::with_capacity(raw.len());
    let mut rest = raw;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let after = &rest[i..];
        let Some(semi) = after.find(';') else {
            return Err(format!(
                "invalid XML escape `{}`",
                after.chars().take(12).collect::<String>()
            ));
        };
        let ent = &after[..=semi];
        let c = match ent {
            "&amp;" => Some('&'),
            "&lt;" => Some('<'),
            "&gt;" => Some('>'),
            "&quot;" => Some('"'),
            "&apos;" => Some('\''),
            _ if numeric && ent.starts_with("&#x") => u32::from_str_radix(&ent[3..ent.len() - 1], 16)
                .ok()
                .and_then(char::from_u32),
            _ if numeric && ent.starts_with("&#") => {
                ent[2..ent.len() - 1].parse().ok().and_then(char::from_u32)
            }
            _ => None,
        };
        match c {
            Some(c) => out.push(c),
            None => return Err(format!("invalid XML escape `{ent}`")),
        }
        rest = &after[semi + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Reads the text of a `.rbxScript` file; the error says what is wrong.
pub fn read_pod_script(src: &str) -> Result<PodScript, String> {
    if src.starts_with('\u{feff}') {
        return Err(
            "it starts with a byte order mark (U+FEFF), which the Robix Pod GUI cannot read: save it without one"
                .into(),
        );
    }
    let mut c = Cur { s: src, i: 0 };
    c.skip_misc()?;
    if c.rest().starts_with("<?xml") {
        // The declaration, then either form.
        match c.rest().find("?>") {
            Some(n) => c.i += n + 2,
            None => return Err("the XML declaration is not closed".into()),
        }
        c.skip_misc()?;
        if c.rest().starts_with("<java") {
            return read_beans(src);
        }
    }
    if !c.eat("<podScript") || c.rest().starts_with(|ch: char| ch.is_ascii_alphanumeric()) {
        return Err("it is not a Robix pod script (no <podScript> element)".into());
    }
    c.attrs()?;
    let mut script = PodScript {
        name: String::new(),
        text: String::new(),
    };
    loop {
        c.skip_misc()?;
        if c.rest().is_empty() {
            return Err("the file ends before </podScript>".into());
        }
        if c.eat("</podScript") {
            c.blanks();
            if !c.eat(">") {
                return Err("</podScript is not closed".into());
            }
            return Ok(script);
        }
        if !c.eat("<") {
            return Err(format!(
                "unexpected text `{}` in <podScript>",
                first_char(c.rest())
            ));
        }
        let tag = c.name().to_string();
        let empty = c.rest().trim_start().starts_with("/>");
        if empty {
            c.blanks();
            c.eat("/>");
        } else {
            c.attrs()?;
        }
        if empty && tag == "text" {
            return Err("its <text/> is empty (an empty script is written <text></text>)".into());
        }
        let value = if empty {
            String::new()
        } else {
            c.text_until_end(&tag, false)?
        };
        match tag.as_str() {
            "name" => script.name = value,
            "text" => script.text = value,
            _ => return Err(format!("unexpected element <{tag}> in <podScript>")),
        }
    }
}

/// The `java.beans.XMLEncoder` form: the strings of the `name` and `text`
/// properties.
fn read_beans(src: &str) -> Result<PodScript, String> {
    let prop = |p: &str| -> Result<Option<String>, String> {
        let key = format!("property=\"{p}\"");
        let Some(at) = src.find(&key) else { return Ok(None) };
        let after = &src[at + key.len()..];
        let Some(open) = after.find("<string>") else {
            return Ok(Some(String::new()));
        };
        let body = &after[open + "<string>".len()..];
        let Some(close) = body.find("</string>") else {
            return Err(format!("the {p} property is not closed"));
        };
        decode(&body[..close], true).map(Some)
    };
    if !src.contains("<java") {
        return Err("it is not a Robix pod script (no <podScript> element)".into());
    }
    let Some(text) = prop("text")? else {
        return Err("it is not a Robix pod script (no text property)".into());
    };
    Ok(PodScript {
        name: prop("name")?.unwrap_or_default(),
        text,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(s: &str) -> Result<String, String> {
        read_pod_script(s).map(|p| p.text)
    }

    #[test]
    fn reads_what_the_pod_gui_writes() {
        let s = "<!-- Robix Pod Script --> \n\n<podScript version=\"1.0.0\">\n <name>demo</name>\n\n <text>macro react\nmove 1 to 800 &amp; &lt;x>\nend\nreact</text>\n</podScript>\n";
        let p = read_pod_script(s).unwrap();
        assert_eq!(p.name, "demo");
        assert_eq!(p.text, "macro react\nmove 1 to 800 & <x>\nend\nreact");
    }

    #[test]
    fn tolerant_where_robix_is() {
        assert_eq!(
            text("<podScript><text>a</text><name>n</name></podScript> junk").unwrap(),
            "a"
        );
        assert_eq!(
            text("<!--a--><!--b-->  <podScript   version = \"2\" ><text>a</text></podScript>").unwrap(),
            "a"
        );
        assert_eq!(text("<podScript><name>x</name></podScript>").unwrap(), "");
        assert_eq!(text("<podScript><name/><text></text></podScript>").unwrap(), "");
        // An XML declaration first, as the Pod GUI reads it.
        assert_eq!(
            text("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- Robix Pod Script -->\n<podScript version=\"1.0.0\"><text>move 1 to 5</text></podScript>")
                .unwrap(),
            "move 1 to 5"
        );
        assert_eq!(
            text("<podScript><text>a\r\nb &gt; &apos;&quot;</text></podScript>").unwrap(),
            "a\r\nb > '\""
        );
        let p =
            read_pod_script("<podScript><name>x</name><name>y</name><!-- c --><text>a</text></podScript>")
                .unwrap();
        assert_eq!(p.name, "y");
    }

    #[test]
    fn refuses_what_robix_refuses() {
        for bad in [
            "move 1 to 5",
            "<podScript><text>&#65;</text></podScript>",
            "<podScript><text>&bogus;</text></podScript>",
            "<podScript><text>a</text><extra/></podScript>",
            "<podScript><text>a</text>",
            "<podScript><text><![CDATA[a]]></text></podScript>",
            // As the Pod GUI: a byte order mark, an empty <text/>.
            "\u{feff}<podScript><text>a</text></podScript>",
            "\u{feff}<?xml version=\"1.0\"?><podScript><text>a</text></podScript>",
            "<podScript><name>n</name><text/></podScript>",
            "<podScript><text /></podScript>",
            "<?xml version=\"1.0\"<podScript><text>a</text></podScript>",
        ] {
            assert!(read_pod_script(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn java_beans_form() {
        let s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<java version=\"1.4.2\" class=\"java.beans.XMLDecoder\">\n <object class=\"com.robix.nexway.PodScript\">\n  <void property=\"name\">\n   <string>old</string>\n  </void>\n  <void property=\"text\">\n   <string>move 1 to 5\nwait &#51;</string>\n  </void>\n </object>\n</java>\n";
        let p = read_pod_script(s).unwrap();
        assert_eq!((p.name.as_str(), p.text.as_str()), ("old", "move 1 to 5\nwait 3"));
    }

    #[test]
    fn extensions() {
        assert!(is_plain_path(Path::new("a/b.rbx")));
        assert!(is_plain_path(Path::new("b.RBXSCRIPT")));
        assert!(is_pod_script_path(Path::new("b.rbxScript")));
        assert!(!is_plain_path(Path::new("b.rsx")));
    }
}
