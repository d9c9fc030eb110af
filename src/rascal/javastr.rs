//! The few `java.lang` string rules the Nexus relies on, reproduced
//! exactly: UTF-16 positions, `Character.isWhitespace`, `String.trim`-like
//! trimming with it, `equalsIgnoreCase`, and `CommonUtil.parseInt`.

/// Length in UTF-16 code units (Java `String.length()`).
pub fn len16(s: &str) -> usize {
    s.chars().map(char::len_utf16).sum()
}

/// Java `Character.isWhitespace`: Unicode space separators except the
/// no-break ones, plus `\t \n \u{b} \u{c} \r` and `\u{1c}..\u{1f}`.
pub fn is_java_whitespace(c: char) -> bool {
    match c {
        '\t' | '\n' | '\u{b}' | '\u{c}' | '\r' | '\u{1c}'..='\u{1f}' => true,
        '\u{a0}' | '\u{2007}' | '\u{202f}' => false,
        ' ' | '\u{1680}' | '\u{2000}'..='\u{200a}' | '\u{2028}' | '\u{2029}' | '\u{205f}' | '\u{3000}' => {
            true
        }
        _ => false,
    }
}

/// Trims Java whitespace from both ends; returns the trimmed text and its
/// offset (in UTF-16 units) inside `s`.
pub fn trim_java(s: &str) -> (&str, usize) {
    let start = s.len() - s.trim_start_matches(is_java_whitespace).len();
    let t = s[start..].trim_end_matches(is_java_whitespace);
    (t, len16(&s[..start]))
}

/// Java `Character.toUpperCase(char)`: the simple (one-character) case
/// mapping. Rust's `to_uppercase` is the full one; where that gives
/// several characters, the simple mapping is the character itself except
/// for the Greek letters with ypogegrammeni, which map to their
/// prosgegrammeni capitals (checked against Java 17 for every UTF-16
/// unit; `fold_is_javas_simple_mapping` keeps the cases that differ).
fn simple_upper(c: char) -> char {
    let shifted = |d: u32| char::from_u32(c as u32 + d).unwrap_or(c);
    match c {
        '\u{1f80}'..='\u{1f87}' | '\u{1f90}'..='\u{1f97}' | '\u{1fa0}'..='\u{1fa7}' => shifted(8),
        '\u{1fb3}' | '\u{1fc3}' | '\u{1ff3}' => shifted(9),
        _ => {
            let mut u = c.to_uppercase();
            match (u.next(), u.next()) {
                (Some(x), None) => x,
                _ => c,
            }
        }
    }
}

/// Java `Character.toLowerCase(char)`: the simple case mapping (only the
/// capital dotted I has a longer full one: its simple lower case is `i`).
fn simple_lower(c: char) -> char {
    if c == '\u{130}' {
        return 'i';
    }
    let mut l = c.to_lowercase();
    match (l.next(), l.next()) {
        (Some(x), None) => x,
        _ => c,
    }
}

fn fold(c: char) -> (char, char) {
    let up = simple_upper(c);
    (up, simple_lower(up))
}

/// Java `String.equalsIgnoreCase`: same length, and each pair of chars is
/// equal after upper-casing or after lower-casing the upper case.
pub fn eq_ignore_case(a: &str, b: &str) -> bool {
    if len16(a) != len16(b) {
        return false;
    }
    let mut bi = b.chars();
    for ca in a.chars() {
        let Some(cb) = bi.next() else { return false };
        if ca == cb {
            continue;
        }
        let (ua, la) = fold(ca);
        let (ub, lb) = fold(cb);
        if ua != ub && la != lb {
            return false;
        }
    }
    bi.next().is_none()
}

/// A key under which names that are [`eq_ignore_case`] are equal: every
/// character as the lower case of its upper case (for hashing macro names).
pub fn fold_key(s: &str) -> String {
    s.chars().map(|c| fold(c).1).collect()
}

/// ASCII-case-insensitive prefix test (all Nexus keywords are ASCII).
pub fn starts_with_ci(s: &str, prefix: &str) -> bool {
    s.as_bytes()
        .get(..prefix.len())
        .is_some_and(|head| head.eq_ignore_ascii_case(prefix.as_bytes()))
}

/// `CommonUtil.parseInt`: an optional `+` or `-`, then ASCII digits only.
/// A lone `+` reads as 0 (`wait +` is accepted, `nod +` repeats forever)
/// but a lone `-` is invalid (`wait -` is 101, `nod -` runs once), as the
/// real Nexus does; the empty string and anything else are invalid.
/// Values must fit a Java `int`.
pub fn parse_int(s: &str) -> Option<i64> {
    let (neg, digits) = match s.as_bytes().first() {
        None => return None,
        Some(b'-') if s.len() == 1 => return None,
        Some(b'-') => (true, &s[1..]),
        Some(b'+') => (false, &s[1..]),
        Some(_) => (false, s),
    };
    let mut v: i64 = 0;
    for b in digits.bytes() {
        if !b.is_ascii_digit() {
            return None;
        }
        v = v.checked_mul(10)?.checked_add(i64::from(b - b'0'))?;
        if v > i64::from(i32::MAX) + 1 {
            return None;
        }
    }
    let v = if neg { -v } else { v };
    (i64::from(i32::MIN)..=i64::from(i32::MAX))
        .contains(&v)
        .then_some(v)
}

/// Like [`parse_int`] but for Java `long` values (`ping time`).
pub fn parse_long(s: &str) -> Option<i64> {
    let (neg, digits) = match s.as_bytes().first() {
        None => return None,
        Some(b'-') => (true, &s[1..]),
        Some(b'+') => (false, &s[1..]),
        Some(_) => (false, s),
    };
    if !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    if digits.is_empty() {
        return Some(0);
    }
    let v: i128 = digits.parse().ok()?;
    let v = if neg { -v } else { v };
    i64::try_from(v).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fold_is_javas_simple_mapping() {
        // (c, Character.toUpperCase(c), Character.toLowerCase(of that)),
        // as Java 17 gives them.
        let java = [
            ('\u{41}', '\u{41}', '\u{61}'),
            ('\u{61}', '\u{41}', '\u{61}'),
            ('\u{df}', '\u{df}', '\u{df}'),
            ('\u{1c5}', '\u{1c4}', '\u{1c6}'),
            ('\u{17f}', '\u{53}', '\u{73}'),
            ('\u{212a}', '\u{212a}', '\u{6b}'),
            ('\u{b5}', '\u{39c}', '\u{3bc}'),
            ('\u{130}', '\u{130}', '\u{69}'),
            ('\u{131}', '\u{49}', '\u{69}'),
            ('\u{1f80}', '\u{1f88}', '\u{1f80}'),
            ('\u{1f97}', '\u{1f9f}', '\u{1f97}'),
            ('\u{1fa7}', '\u{1faf}', '\u{1fa7}'),
            ('\u{1f88}', '\u{1f88}', '\u{1f80}'),
            ('\u{1fb3}', '\u{1fbc}', '\u{1fb3}'),
            ('\u{1fc3}', '\u{1fcc}', '\u{1fc3}'),
            ('\u{1ff3}', '\u{1ffc}', '\u{1ff3}'),
            ('\u{1fbc}', '\u{1fbc}', '\u{1fb3}'),
            ('\u{3c2}', '\u{3a3}', '\u{3c3}'),
            ('\u{1e9e}', '\u{1e9e}', '\u{df}'),
        ];
        for (c, up, low) in java {
            assert_eq!(fold(c), (up, low), "{c}");
        }
    }

    #[test]
    fn java_rules() {
        assert_eq!(parse_int("+"), Some(0));
        assert_eq!(parse_int("-"), None);
        assert_eq!(parse_int("-0"), Some(0));
        assert_eq!(parse_int("-3"), Some(-3));
        assert_eq!(parse_int(""), None);
        assert_eq!(parse_int(" 3"), None);
        assert_eq!(parse_int("1.5"), None);
        assert_eq!(parse_int("2147483647"), Some(2147483647));
        assert_eq!(parse_int("2147483648"), None);
        assert_eq!(parse_int("-2147483648"), Some(-2147483648));
        assert!(eq_ignore_case("React", "rEACT"));
        // Java's simple mappings: the capital dotted I lower-cases to `i`,
        // ypogegrammeni to prosgegrammeni.
        assert!(eq_ignore_case("\u{130}nc", "inc"));
        assert!(eq_ignore_case("\u{130}NC", "Inc"));
        assert_eq!(fold_key("\u{130}nc"), fold_key("INC"));
        assert!(eq_ignore_case("\u{1f80}", "\u{1f88}"));
        assert!(eq_ignore_case("\u{1fb3}", "\u{1fbc}"));
        assert!(!eq_ignore_case("\u{df}", "ss"));
        assert!(!eq_ignore_case("react", "reacts"));
        assert_eq!(fold_key("ReAct"), fold_key("rEACT"));
        assert_eq!(fold_key("\u{3a3}"), fold_key("\u{3c2}"));
        assert!(eq_ignore_case("\u{3a3}", "\u{3c2}"));
        assert_eq!(trim_java("\r\n  ab c\t"), ("ab c", 4));
        assert!(!is_java_whitespace('\u{a0}'));
        assert_eq!(len16("a😀"), 3);
        assert_eq!(parse_long("1797149166195"), Some(1797149166195));
    }
}
