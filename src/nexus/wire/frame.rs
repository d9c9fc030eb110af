//! Cutting a byte stream into `<msg>` frames, incrementally.
//!
//! The dialect has no length prefix and is not well-formed XML (raw `<`
//! and `>` inside attribute values, raw `>` in text), so the framer follows
//! the same lexical states as the real lexer: text, tag, quoted value. A
//! frame runs from the `<` of `<msg` to the `>` that closes its element.
//!
//! Hostile input is bounded: a frame longer than `max_bytes` or nested
//! deeper than `max_depth` is dropped (reported as [`Frame::Oversized`]
//! with its first bytes, so a reply can carry its id), and the framer then
//! skips to the next `<msg`, as the Nexus does after any error. A `<msg`
//! tag inside an unfinished frame also ends it ([`Frame::Broken`]) and
//! starts a new one. Bytes outside frames are skipped. Memory use is at
//! most `max_bytes` plus a few bytes of state.

/// One event out of the framer.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Frame {
    /// A complete `<msg ...>...</msg>` (or `<msg/>`).
    Msg(Vec<u8>),
    /// A frame cut short by the start of the next `<msg`.
    Broken(Vec<u8>),
    /// A frame over the size or depth limit; its first bytes.
    Oversized(Vec<u8>),
}

/// How many leading bytes of an oversized frame are kept.
const HEAD: usize = 64;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum St {
    /// After `<`: optional blanks, optional `/`, then the name.
    TagStart,
    /// Reading the tag name.
    TagName,
    /// Inside a tag after its name.
    Tag,
    /// Inside a quoted attribute value.
    Quote,
    /// Text content.
    Content,
}

/// Longest candidate `<...` kept while looking for `<msg` outside frames.
const CANDIDATE: usize = 64;

pub struct Framer {
    max_bytes: usize,
    max_depth: usize,
    st: St,
    /// Inside a frame (its `<msg` has been seen).
    in_frame: bool,
    /// Bytes of the current frame (from its `<`), or of a candidate `<...`
    /// while outside.
    buf: Vec<u8>,
    depth: usize,
    closing: bool,
    /// Last non-blank byte seen inside the current tag.
    last: u8,
    name: [u8; 3],
    name_len: usize,
    /// Where the current tag starts in `buf`.
    tag_at: usize,
}

fn is_name(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

fn is_blank(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\n')
}

impl Framer {
    pub fn new(max_bytes: usize, max_depth: usize) -> Framer {
        Framer {
            max_bytes,
            max_depth,
            st: St::Content,
            in_frame: false,
            buf: Vec::new(),
            depth: 0,
            closing: false,
            last: 0,
            name: [0; 3],
            name_len: 0,
            tag_at: 0,
        }
    }

    /// Feeds bytes; returns the frames they complete.
    pub fn feed(&mut self, data: &[u8]) -> Vec<Frame> {
        let mut out = Vec::new();
        for &b in data {
            self.byte(b, &mut out);
        }
        out
    }

    /// True when no partial frame is buffered.
    pub fn is_idle(&self) -> bool {
        !self.in_frame && self.buf.is_empty()
    }

    /// Bytes buffered for the frame in progress.
    pub fn pending(&self) -> usize {
        self.buf.len()
    }

    fn reset(&mut self) {
        self.in_frame = false;
        self.buf.clear();
        self.depth = 0;
        self.st = St::Content;
    }

    fn begin_tag(&mut self) {
        self.st = St::TagStart;
        self.closing = false;
        self.name_len = 0;
        self.last = b'<';
        self.tag_at = self.buf.len() - 1;
    }

    fn push_name(&mut self, b: u8) {
        if let Some(slot) = self.name.get_mut(self.name_len) {
            *slot = b;
        }
        self.name_len = (self.name_len + 1).min(4);
    }

    fn name_is_msg(&self) -> bool {
        !self.closing && self.name_len == 3 && &self.name == b"msg"
    }

    fn byte(&mut self, b: u8, out: &mut Vec<Frame>) {
        if !self.in_frame {
            self.outside(b, out);
            return;
        }
        self.buf.push(b);
        if self.buf.len() > self.max_bytes {
            out.push(Frame::Oversized(self.buf.iter().take(HEAD).copied().collect()));
            self.reset();
            return;
        }
        match self.st {
            St::Content => {
                if b == b'<' {
                    self.begin_tag();
                }
            }
            St::TagStart => {
                if is_blank(b) {
                } else if b == b'/' && !self.closing {
                    self.closing = true;
                } else if is_name(b) {
                    self.st = St::TagName;
                    self.push_name(b);
                } else {
                    self.st = St::Tag;
                    self.tag_byte(b, out);
                }
            }
            St::TagName => {
                if is_name(b) {
                    self.push_name(b);
                    return;
                }
                if self.name_is_msg() {
                    // A new `<msg` inside an unfinished frame: resync here.
                    let tail = self.buf.split_off(self.tag_at.min(self.buf.len()));
                    let broken = std::mem::replace(&mut self.buf, tail);
                    out.push(Frame::Broken(broken));
                    self.depth = 0;
                    self.tag_at = 0;
                }
                self.st = St::Tag;
                self.tag_byte(b, out);
            }
            St::Tag => self.tag_byte(b, out),
            St::Quote => {
                if b == b'"' {
                    self.st = St::Tag;
                    self.last = b;
                }
            }
        }
    }

    /// Looking for `<msg` outside frames.
    fn outside(&mut self, b: u8, out: &mut Vec<Frame>) {
        if self.buf.is_empty() {
            if b == b'<' {
                self.buf.push(b);
                self.begin_tag();
            }
            return;
        }
        self.buf.push(b);
        let keep = match self.st {
            St::TagStart if is_blank(b) => true,
            St::TagStart | St::TagName if is_name(b) => {
                self.st = St::TagName;
                self.push_name(b);
                self.name_len <= 3
            }
            St::TagName if self.name_is_msg() => {
                self.in_frame = true;
                self.depth = 0;
                self.st = St::Tag;
                self.last = 0;
                self.tag_byte(b, out);
                return;
            }
            _ => false,
        };
        if !keep || self.buf.len() > CANDIDATE {
            self.buf.clear();
            self.st = St::Content;
            if b == b'<' {
                self.buf.push(b);
                self.begin_tag();
            }
        }
    }

    fn tag_byte(&mut self, b: u8, out: &mut Vec<Frame>) {
        match b {
            b'"' => self.st = St::Quote,
            b'>' => {
                let self_closing = self.last == b'/';
                if self.closing {
                    self.depth = self.depth.saturating_sub(1);
                } else if !self_closing {
                    self.depth += 1;
                }
                if self.depth == 0 {
                    out.push(Frame::Msg(std::mem::take(&mut self.buf)));
                    self.reset();
                    return;
                }
                if self.depth > self.max_depth {
                    out.push(Frame::Oversized(self.buf.iter().take(HEAD).copied().collect()));
                    self.reset();
                    return;
                }
                self.st = St::Content;
            }
            b'<' => {
                // A `<` inside a tag: the tag is broken; read on as a new tag.
                self.begin_tag();
                return;
            }
            _ => {}
        }
        if !is_blank(b) {
            self.last = b;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn msgs(frames: Vec<Frame>) -> Vec<String> {
        frames
            .into_iter()
            .map(|f| match f {
                Frame::Msg(b) => format!("M:{}", String::from_utf8_lossy(&b)),
                Frame::Broken(b) => format!("B:{}", String::from_utf8_lossy(&b)),
                Frame::Oversized(b) => format!("O:{}", String::from_utf8_lossy(&b)),
            })
            .collect()
    }

    #[test]
    fn frames_and_raw_brackets() {
        let mut f = Framer::new(1000, 8);
        let s = "junk <x/> \n<msg><openAck><nexus repName=\"a&amp;b <c>-0\"/></openAck></msg>  <msg id=\"1\"><OK/></msg>";
        assert_eq!(
            msgs(f.feed(s.as_bytes())),
            vec![
                "M:<msg><openAck><nexus repName=\"a&amp;b <c>-0\"/></openAck></msg>",
                "M:<msg id=\"1\"><OK/></msg>"
            ]
        );
        assert!(f.is_idle());
    }

    #[test]
    fn byte_by_byte_and_text_with_gt() {
        let s = "<msg><pss podId=\"1\"><quickScript scriptMod=\"2\">a > b</quickScript></pss></msg>";
        let mut f = Framer::new(1000, 8);
        let mut all = Vec::new();
        for b in s.bytes() {
            all.extend(f.feed(&[b]));
        }
        assert_eq!(msgs(all), vec![format!("M:{s}")]);
    }

    #[test]
    fn resync_and_limits() {
        let mut f = Framer::new(60, 3);
        let got = msgs(f.feed(b"<msg id=\"1\"><ping time=\"1\"/><msg id=\"2\"><ping/></msg>"));
        assert_eq!(
            got,
            vec![
                "B:<msg id=\"1\"><ping time=\"1\"/>",
                "M:<msg id=\"2\"><ping/></msg>"
            ]
        );
        let got = msgs(f.feed(b"<msg id=\"3\"><a><b><c><d></d></c></b></a></msg><msg/>"));
        assert_eq!(got, vec!["O:<msg id=\"3\"><a><b><c>", "M:<msg/>"]);
        let long = format!("<msg id=\"4\"><x>{}</x></msg><msg/>", "y".repeat(100));
        let got = msgs(f.feed(long.as_bytes()));
        assert_eq!(got.len(), 2);
        assert!(got[0].starts_with("O:<msg id=\"4\">"));
        assert_eq!(got[1], "M:<msg/>");
        assert_eq!(msgs(f.feed(b"<msgx><msg/>")), vec!["M:<msg/>"]);
        assert_eq!(msgs(f.feed(b"< msg >< / msg >")), vec!["M:< msg >< / msg >"]);
    }
}
