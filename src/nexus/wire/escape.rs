//! The asymmetric escaping of the Nexus dialect (docs/nexus.md, "Framing"): a sender
//! escapes only `&` and `"` in attribute values and only `&` and `<` in
//! text; a receiver decodes the five XML entities and rejects any other
//! `&...;` (error 516).

/// Escapes an attribute value as the Robix sender does.
pub fn attr(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

/// Escapes text content as the Robix sender does.
pub fn text(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            _ => out.push(c),
        }
    }
    out
}

/// Decodes `&amp; &lt; &gt; &quot; &apos;`. On an unknown or unterminated
/// reference returns the byte offset of its `&` and its text.
pub fn decode(s: &str) -> Result<String, (usize, String)> {
    if !s.contains('&') {
        return Ok(s.to_string());
    }
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    let mut base = 0;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let after = &rest[i..];
        let (rep, len) = match after.find(';') {
            Some(j) if j <= 8 => {
                let name = &after[1..j];
                let rep = match name {
                    "amp" => '&',
                    "lt" => '<',
                    "gt" => '>',
                    "quot" => '"',
                    "apos" => '\'',
                    _ => return Err((base + i, after[..=j].to_string())),
                };
                (rep, j + 1)
            }
            _ => {
                let end = after.char_indices().nth(8).map_or(after.len(), |(k, _)| k);
                return Err((base + i, after[..end].to_string()));
            }
        };
        out.push(rep);
        base += i + len;
        rest = &after[len..];
    }
    out.push_str(rest);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn asymmetric() {
        assert_eq!(attr("a&b <c>\"d"), "a&amp;b <c>&quot;d");
        assert_eq!(text("a&b <c>\"d"), "a&amp;b &lt;c>\"d");
        assert_eq!(decode("a&amp;b &lt;c&gt;&quot;&apos;").unwrap(), "a&b <c>\"'");
        assert_eq!(decode("x &nbsp; y"), Err((2, "&nbsp;".to_string())));
        assert!(decode("x & y").is_err());
        assert_eq!(decode(&attr("&<>\"")).unwrap(), "&<>\"");
        assert_eq!(decode(&text("&<>\"")).unwrap(), "&<>\"");
    }
}
