//! `file://` URIs and paths, both ways (RFC 8089 as editors write them:
//! percent-encoded UTF-8, `file:///C:/...` on Windows). A document whose
//! URI is not a file (`untitled:`) has no path: it imports nothing.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use lsp_types::Uri;

/// The path of a `file:` URI.
pub fn to_path(uri: &Uri) -> Option<PathBuf> {
    let s = uri.as_str();
    let rest = s.strip_prefix("file://").or_else(|| s.strip_prefix("FILE://"))?;
    // `file://host/path`: only an empty host or `localhost` is this machine.
    let path = match rest.find('/') {
        Some(0) => rest,
        Some(i) if rest.get(..i).is_some_and(|h| h.eq_ignore_ascii_case("localhost")) => rest.get(i..)?,
        _ => return None,
    };
    let path = path.split(['?', '#']).next().unwrap_or(path);
    let decoded = percent_decode(path)?;
    if cfg!(windows) {
        // `/C:/dir` is `C:/dir`.
        let trimmed = decoded.strip_prefix('/').filter(|p| p.get(1..2) == Some(":"));
        return Some(PathBuf::from(trimmed.unwrap_or(&decoded)));
    }
    Some(PathBuf::from(decoded))
}

/// The `file:` URI of an absolute path (`None` for a path that is not
/// absolute or not UTF-8).
pub fn from_path(path: &Path) -> Option<Uri> {
    if !path.is_absolute() {
        return None;
    }
    let text = path.to_str()?.replace('\\', "/");
    let mut out = String::from("file://");
    if !text.starts_with('/') {
        out.push('/');
    }
    for b in text.bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~:".contains(&b) {
            out.push(char::from(b));
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    Uri::from_str(&out).ok()
}

fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while let Some(&c) = b.get(i) {
        if c == b'%' {
            let hex = s.get(i + 1..i + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(c);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uri(s: &str) -> Uri {
        Uri::from_str(s).unwrap_or_else(|e| panic!("{s}: {e}"))
    }

    #[test]
    fn paths_and_uris_both_ways() {
        #[cfg(unix)]
        {
            let p = Path::new("/home/ro bot/été/arm#1.rsx");
            let u = from_path(p).unwrap_or_else(|| uri("file:///"));
            assert_eq!(u.as_str(), "file:///home/ro%20bot/%C3%A9t%C3%A9/arm%231.rsx");
            assert_eq!(to_path(&u).as_deref(), Some(p));
            assert_eq!(
                to_path(&uri("file://localhost/tmp/a.rsx")).as_deref(),
                Some(Path::new("/tmp/a.rsx"))
            );
        }
        assert_eq!(to_path(&uri("untitled:Untitled-1")), None);
        assert_eq!(to_path(&uri("file://server/share/a.rsx")), None);
        assert_eq!(to_path(&uri("file:///a%FF.rsx")), None);
        assert_eq!(from_path(Path::new("relative.rsx")), None);
    }
}
