//! The layering of `src/` ("data flows one way", `src/lib.rs`): every
//! `crate::MODULE` a module names outside its `#[cfg(test)]` code must be
//! in a lower layer than the module itself, or be one of the named
//! exceptions below. The layers are written once, in the Layers table of
//! docs/architecture.md, which this test reads: a new module goes into a
//! layer there; a new edge upwards or sideways fails with the file, the
//! line and the edge. Each module is in a column too (base, front end,
//! runtime, devices, joins, tools, top): the invariants of the columns
//! (docs/architecture.md, under the table) are checked here as well.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers, lowest first, as docs/architecture.md writes them once
/// (its "Layers" table: a row per layer, the modules in backticks in the
/// second column). A module may use the modules of the layers below its
/// own, never its own layer's nor a higher one's.
fn layers() -> &'static [Vec<String>] {
    static LAYERS: std::sync::OnceLock<Vec<Vec<String>>> = std::sync::OnceLock::new();
    LAYERS.get_or_init(|| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/architecture.md");
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
        let layers = layer_table(&text);
        assert!(
            layers.len() >= 10,
            "docs/architecture.md has no Layers table: {layers:?}"
        );
        layers
    })
}

/// The rows of the table under `## Layers`: the backticked names of each
/// row's second column.
fn layer_table(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .skip_while(|l| l.trim() != "## Layers")
        .skip(1)
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .filter(|l| !l.starts_with("|---"))
        .skip(1)
        .map(|row| {
            let modules = row.split('|').nth(2).unwrap_or("");
            modules
                .split('`')
                .skip(1)
                .step_by(2)
                .map(str::to_string)
                .collect()
        })
        .collect()
}

/// The column of every module, from the same table: a row's modules
/// are written `COLUMN: `a`, `b`; COLUMN: `c``.
fn columns() -> &'static BTreeMap<String, String> {
    static COLUMNS: std::sync::OnceLock<BTreeMap<String, String>> = std::sync::OnceLock::new();
    COLUMNS.get_or_init(|| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/architecture.md");
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
        column_table(&text)
    })
}

/// The column of each module in the rows of the table under `## Layers`.
fn column_table(text: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let rows = text
        .lines()
        .skip_while(|l| l.trim() != "## Layers")
        .skip(1)
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .filter(|l| !l.starts_with("|---"))
        .skip(1);
    for row in rows {
        for part in row.split('|').nth(2).unwrap_or("").split(';') {
            let (column, modules) = part.split_once(':').unwrap_or(("", part));
            for m in modules.split('`').skip(1).step_by(2) {
                out.insert(m.to_string(), column.trim().to_string());
            }
        }
    }
    out
}

/// The columns, and the columns (or single modules) each may use besides
/// its own and the base's: the invariants docs/architecture.md writes
/// under the Layers table. `None`: any lower row.
fn may_use(column: &str) -> Option<&'static [&'static str]> {
    match column {
        "base" => Some(&[]),
        // Nothing but the base: the motion vocabulary it shares with the
        // devices is the base's `vocab` (see
        // `the_front_end_and_the_devices_meet_only_in_the_vocabulary`), and
        // its constants are `ir::Literal`s, never run-time values.
        "front end" => Some(&[]),
        // `value` uses the base only (`value_is_plain_data`); the VM lowers
        // the resolved program and runs it with the host it is lent.
        "runtime" => Some(&["front end", "devices", "host", "native"]),
        "devices" => Some(&[]),
        "joins" | "tools" | "top" => None,
        _ => panic!("docs/architecture.md's Layers table has no column `{column}`"),
    }
}

/// Edges the layers do not allow but the design needs: (from, to, why).
/// None today; an entry needs its reason.
const EXCEPTIONS: &[(&str, &str, &str)] = &[];

/// One `crate::` reference: the module named, and the line.
#[derive(Debug, PartialEq, Eq)]
struct Ref {
    module: String,
    line: usize,
}

/// The text with comments, string and character literals blanked out
/// (newlines kept, so lines still count).
fn code_only(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let blank = |c: u8| if c == b'\n' { b'\n' } else { b' ' };
    let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let prev_ident = i > 0 && ident(b[i - 1]);
        if c == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                out.push(b' ');
                i += 1;
            }
        } else if c == b'/' && b.get(i + 1) == Some(&b'*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
                    depth += 1;
                    out.extend([b' ', b' ']);
                    i += 2;
                } else if b[i] == b'*' && b.get(i + 1) == Some(&b'/') {
                    depth -= 1;
                    out.extend([b' ', b' ']);
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
        } else if c == b'r' && !prev_ident && matches!(b.get(i + 1), Some(b'"' | b'#')) {
            // A raw string: r"…", r#"…"#.
            let mut j = i + 1;
            while b.get(j) == Some(&b'#') {
                j += 1;
            }
            if b.get(j) != Some(&b'"') {
                out.push(c);
                i += 1;
                continue;
            }
            let hashes = j - i - 1;
            let mut k = j + 1;
            while k < b.len()
                && !(b[k] == b'"' && b[k + 1..].iter().take(hashes).filter(|&&h| h == b'#').count() == hashes)
            {
                k += 1;
            }
            let end = (k + 1 + hashes).min(b.len());
            out.extend(b[i..end].iter().map(|&c| blank(c)));
            i = end;
        } else if c == b'"' {
            out.push(b' ');
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\\' {
                    out.push(b' ');
                    i += 1;
                }
                if i < b.len() {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
            out.push(b' ');
            i += 1;
        } else if c == b'\'' {
            // A character literal ('x', '\n', '\u{1F600}'), or a lifetime.
            let end = if b.get(i + 1) == Some(&b'\\') {
                // The escaped character, then the closing quote.
                b.get(i + 3..)
                    .and_then(|rest| rest.iter().position(|&c| c == b'\''))
                    .map(|p| i + 4 + p)
            } else {
                let len = text[i + 1..].chars().next().map_or(1, char::len_utf8);
                (b.get(i + 1 + len) == Some(&b'\'')).then_some(i + 2 + len)
            };
            match end {
                Some(e) => {
                    out.extend(b[i..e].iter().map(|&c| blank(c)));
                    i = e;
                }
                None => {
                    out.push(c);
                    i += 1;
                }
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    // Only ASCII bytes were replaced, by ASCII: still UTF-8.
    String::from_utf8(out).expect("blanking keeps UTF-8")
}

/// `code` without its `#[cfg(test)]` items (blanked), and the names of the
/// test-only module files it declares (`#[cfg(test)] mod tests;`).
fn without_tests(code: &str) -> (String, Vec<String>) {
    let mut b = code.as_bytes().to_vec();
    let mut test_mods = Vec::new();
    let attr = b"#[cfg(test)]";
    let mut from = 0;
    while let Some(at) = find(&b, attr, from) {
        let mut i = at + attr.len();
        let mut end = None;
        let mut depth = 0i32;
        while i < b.len() {
            match b[i] {
                b'(' | b'[' => depth += 1,
                b')' | b']' => depth -= 1,
                b';' if depth == 0 => {
                    end = Some(i + 1);
                    break;
                }
                b'{' if depth == 0 => {
                    let mut braces = 0;
                    while i < b.len() {
                        match b[i] {
                            b'{' => braces += 1,
                            b'}' => {
                                braces -= 1;
                                if braces == 0 {
                                    break;
                                }
                            }
                            _ => {}
                        }
                        i += 1;
                    }
                    end = Some((i + 1).min(b.len()));
                    break;
                }
                _ => {}
            }
            i += 1;
        }
        let end = end.unwrap_or(b.len());
        let item = String::from_utf8_lossy(&b[at + attr.len()..end]).into_owned();
        let words: Vec<&str> = item
            .split(|c: char| c.is_whitespace() || c == ';')
            .filter(|w| !w.is_empty())
            .collect();
        if let [.., "mod", name] = words.as_slice() {
            test_mods.push(name.to_string());
        }
        for c in &mut b[at..end] {
            if *c != b'\n' {
                *c = b' ';
            }
        }
        from = end;
    }
    (String::from_utf8(b).expect("blanking keeps UTF-8"), test_mods)
}

fn find(hay: &[u8], needle: &[u8], from: usize) -> Option<usize> {
    hay.get(from..)?
        .windows(needle.len())
        .position(|w| w == needle)
        .map(|p| p + from)
}

/// The top-level modules `code` names: `crate::NAME`, `crate::{A, B::C}`,
/// and `super::` chains that reach the crate root from a module `depth`
/// levels down (`src/run.rs` is 1, `src/driver/target/sim.rs` 3).
fn crate_refs(code: &str, depth: usize) -> Vec<Ref> {
    let b = code.as_bytes();
    let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let word_at = |i: usize| -> String {
        b[i..]
            .iter()
            .take_while(|&&c| ident(c))
            .map(|&c| c as char)
            .collect()
    };
    let line_of = |i: usize| b[..i].iter().filter(|&&c| c == b'\n').count() + 1;
    let mut refs = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts_path = i == 0 || !(ident(b[i - 1]) || b[i - 1] == b':');
        let (root, len) = if starts_path && b[i..].starts_with(b"crate::") {
            (true, 7)
        } else if starts_path && b[i..].starts_with(b"super::") {
            let mut n = 0;
            let mut j = i;
            while b[j..].starts_with(b"super::") {
                n += 1;
                j += 7;
            }
            (n >= depth, j - i)
        } else {
            i += 1;
            continue;
        };
        let mut j = i + len;
        if !root {
            i = j;
            continue;
        }
        if b.get(j) == Some(&b'{') {
            // A group: the first name of every entry at its top level.
            let mut level = 0;
            let mut expect = true;
            while j < b.len() {
                match b[j] {
                    b'{' => {
                        level += 1;
                        if level == 1 {
                            expect = true;
                        }
                    }
                    b'}' => {
                        level -= 1;
                        if level == 0 {
                            break;
                        }
                    }
                    b',' if level == 1 => expect = true,
                    c if level == 1 && expect && ident(c) => {
                        let w = word_at(j);
                        j += w.len();
                        refs.push(Ref {
                            module: w,
                            line: line_of(i),
                        });
                        expect = false;
                        continue;
                    }
                    _ => {}
                }
                j += 1;
            }
        } else {
            let w = word_at(j);
            if !w.is_empty() {
                j += w.len();
                refs.push(Ref {
                    module: w,
                    line: line_of(i),
                });
            }
        }
        i = j.max(i + 1);
    }
    refs.retain(|r| r.module != "self" && r.module != "super");
    refs
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()));
    for e in entries {
        let p = e.expect("a directory entry").path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// Where the files of a file's child modules are: `a/mod.rs` → `a/`,
/// `a/b.rs` → `a/b/`.
fn child_dir(rel: &Path) -> PathBuf {
    let parent = rel.parent().map(Path::to_path_buf).unwrap_or_default();
    match rel.file_stem().and_then(|s| s.to_str()) {
        Some("mod") => parent,
        Some(stem) => parent.join(stem),
        None => parent,
    }
}

/// Every edge between top-level modules: (from, to) → where, as
/// `src/FILE:LINE`.
fn edges() -> BTreeMap<(String, String), Vec<String>> {
    let root = src();
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    files.sort();
    let mut scanned = Vec::new();
    let mut test_only: BTreeSet<PathBuf> = BTreeSet::new();
    for path in &files {
        let rel = path.strip_prefix(&root).expect("under src").to_path_buf();
        // lib.rs only declares the modules; main.rs is the binary's crate.
        if rel == Path::new("lib.rs") || rel == Path::new("main.rs") {
            continue;
        }
        let text =
            std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
        let (code, test_mods) = without_tests(&code_only(&text));
        let dir = child_dir(&rel);
        for m in test_mods {
            test_only.insert(dir.join(format!("{m}.rs")));
            test_only.insert(dir.join(&m).join("mod.rs"));
        }
        scanned.push((rel, code));
    }
    let mut out: BTreeMap<(String, String), Vec<String>> = BTreeMap::new();
    for (rel, code) in scanned {
        if test_only
            .iter()
            .any(|t| rel.starts_with(t.with_extension("")) || rel == *t)
        {
            continue;
        }
        let parts: Vec<String> = rel.iter().map(|c| c.to_string_lossy().into_owned()).collect();
        let top = parts[0].trim_end_matches(".rs").to_string();
        let depth = parts.len() - usize::from(parts.last().is_some_and(|p| p == "mod.rs"));
        for r in crate_refs(&code, depth) {
            if r.module != top {
                out.entry((top.clone(), r.module)).or_default().push(format!(
                    "src/{}:{}",
                    rel.display(),
                    r.line
                ));
            }
        }
    }
    out
}

fn layer_of(module: &str) -> Option<usize> {
    layers().iter().position(|ms| ms.iter().any(|m| m == module))
}

/// The top-level modules `src/` has (files and directories).
fn modules_on_disk() -> BTreeSet<String> {
    let entries = std::fs::read_dir(src()).expect("src/ is readable");
    entries
        .map(|e| e.expect("a directory entry").path())
        .filter_map(|p| {
            let name = p.file_name()?.to_str()?.to_string();
            if p.is_dir() {
                Some(name)
            } else {
                name.strip_suffix(".rs").map(str::to_string)
            }
        })
        .filter(|m| m != "lib" && m != "main")
        .collect()
}

#[test]
fn every_module_is_in_exactly_one_layer() {
    let on_disk = modules_on_disk();
    let mut listed = BTreeSet::new();
    for ms in layers() {
        for m in ms {
            assert!(listed.insert(m.clone()), "`{m}` is in two layers");
        }
    }
    let missing: Vec<_> = on_disk.difference(&listed).collect();
    assert!(
        missing.is_empty(),
        "put these modules into a layer of docs/architecture.md's Layers table: {missing:?}"
    );
    let stale: Vec<_> = listed.difference(&on_disk).collect();
    assert!(
        stale.is_empty(),
        "docs/architecture.md's Layers table names modules src/ does not have: {stale:?}"
    );
    for (from, to, why) in EXCEPTIONS {
        assert!(
            !why.trim().is_empty(),
            "the exception {from} -> {to} needs its reason"
        );
        assert!(
            layer_of(from) <= layer_of(to),
            "{from} -> {to} is allowed by the layers: drop the exception"
        );
    }
}

#[test]
fn data_flows_one_way() {
    let edges = edges();
    assert!(
        edges.contains_key(&("cli".to_string(), "driver".to_string())),
        "the scan found no `crate::` edges at all: {edges:?}"
    );
    let mut wrong = Vec::new();
    for ((from, to), places) in &edges {
        let allowed = match (layer_of(from), layer_of(to)) {
            (Some(f), Some(t)) => t < f || EXCEPTIONS.iter().any(|(a, b, _)| a == from && b == to),
            _ => false,
        };
        if !allowed {
            let why = match (layer_of(from), layer_of(to)) {
                (_, None) => format!("`crate::{to}` is not a module of the Layers table"),
                (Some(f), Some(t)) if t == f => format!("{from} and {to} are in the same layer"),
                _ => format!("{to} is in a higher layer than {from}"),
            };
            for p in places {
                wrong.push(format!("{p}: {from} -> {to} ({why})"));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "edges against the layering (docs/architecture.md, Layers):\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_columns_keep_their_invariants() {
    let columns = columns();
    for ms in layers() {
        for m in ms {
            let c = columns.get(m).unwrap_or_else(|| panic!("`{m}` has no column"));
            may_use(c);
        }
    }
    let mut wrong = Vec::new();
    for ((from, to), places) in &edges() {
        let (Some(fc), Some(tc)) = (columns.get(from), columns.get(to)) else {
            continue;
        };
        let allowed = tc == "base"
            || fc == tc
            || may_use(fc).is_none_or(|ok| ok.contains(&tc.as_str()) || ok.contains(&to.as_str()));
        if !allowed {
            for p in places {
                wrong.push(format!("{p}: {from} ({fc}) -> {to} ({tc})"));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "edges against the columns' invariants (docs/architecture.md, Layers):\n{}",
        wrong.join("\n")
    );
}

#[test]
fn value_is_plain_data() {
    let columns = columns();
    assert_eq!(columns.get("value").map(String::as_str), Some("runtime"));
    let uses: Vec<String> = edges()
        .into_iter()
        .filter(|((from, to), _)| from == "value" && columns.get(to).map(String::as_str) != Some("base"))
        .map(|((_, to), places)| format!("{to}: {}", places.join(", ")))
        .collect();
    assert!(
        uses.is_empty(),
        "`value` uses only the base; it names:\n{}",
        uses.join("\n")
    );
}

#[test]
fn the_front_end_and_the_devices_meet_only_in_the_vocabulary() {
    let columns = columns();
    let column = |m: &str| columns.get(m).map(String::as_str);
    assert_eq!(
        column("vocab"),
        Some("base"),
        "the motion vocabulary is in the base"
    );
    let edges = edges();
    for user in ["lexer", "parser", "robot", "rascal"] {
        assert!(
            edges.contains_key(&(user.to_string(), "vocab".to_string())),
            "`{user}` reads its command words or motion shapes from `vocab`"
        );
    }
    let wrong: Vec<String> = edges
        .iter()
        .filter(|((from, to), _)| {
            matches!(
                (column(from), column(to)),
                (Some("front end"), Some("devices")) | (Some("devices"), Some("front end"))
            )
        })
        .flat_map(|((from, to), places)| places.iter().map(move |p| format!("{p}: {from} -> {to}")))
        .collect();
    assert!(
        wrong.is_empty(),
        "the front end and the devices share the motion vocabulary (`vocab`), never each other:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_scan_sees_code_only() {
    let text = r##"
use crate::a::X;
use crate::{b, c::{D, E}, d as e};
// crate::comment
/* crate::block /* nested crate::x */ crate::still */
let s = "crate::string \" crate::escaped";
let r = r#"crate::raw " crate::raw2"#;
let c = '"'; let q = '\''; fn f<'a>(x: &'a str) -> &'a str { crate::f::g(x) }
$crate::value::V
pub(crate) fn h() { super::super::up::z() }
#[cfg(test)]
mod tests {
    use crate::hidden;
    fn t() { if x { crate::hidden2 } }
}
#[cfg(test)]
mod more;
fn after() { crate::after::y() }
"##;
    let (code, test_mods) = without_tests(&code_only(text));
    assert_eq!(test_mods, ["more"]);
    let names = |depth| -> Vec<(String, usize)> {
        crate_refs(&code, depth)
            .into_iter()
            .map(|r| (r.module, r.line))
            .collect()
    };
    let want = |extra: &[(&str, usize)]| -> Vec<(String, usize)> {
        let mut w: Vec<(&str, usize)> = vec![("a", 2), ("b", 3), ("c", 3), ("d", 3), ("f", 8), ("value", 9)];
        w.extend_from_slice(extra);
        w.sort_by_key(|&(_, l)| l);
        w.push(("after", 18));
        w.into_iter().map(|(m, l)| (m.to_string(), l)).collect()
    };
    // Two levels down, `super::super::up` is the crate's `up`.
    assert_eq!(names(2), want(&[("up", 10)]));
    assert_eq!(names(3), want(&[]));
}

/// Inside one directory of `src/` (`dir`, whose modules other files name
/// as `crate::PATH::`): the sibling modules each file names, and the
/// names it takes from the directory's own `mod.rs` instead (as
/// `src/FILE:LINE: NAME`).
fn siblings(dir: &str, path: &str) -> (BTreeMap<String, BTreeSet<String>>, Vec<String>) {
    let root = src().join(dir);
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    files.retain(|p| p.parent() == Some(root.as_path()));
    let stem = |p: &Path| p.file_stem().and_then(|s| s.to_str()).unwrap_or("").to_string();
    let names: BTreeSet<String> = files.iter().map(|p| stem(p)).filter(|s| s != "mod").collect();
    let mut edges = BTreeMap::new();
    let mut from_parent = Vec::new();
    for p in files.iter().filter(|p| stem(p) != "mod") {
        let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("cannot read {}: {e}", p.display()));
        let (code, _) = without_tests(&code_only(&text));
        // Only paths into this directory keep the `crate::` the scan
        // looks for.
        let code = code
            .replace("crate::", "CRATE::")
            .replace(&format!("CRATE::{path}::"), "crate::")
            .replace("super::", "crate::");
        let mut used = BTreeSet::new();
        for r in crate_refs(&code, 1) {
            if names.contains(&r.module) {
                used.insert(r.module);
            } else {
                from_parent.push(format!("src/{dir}/{}.rs:{}: {}", stem(p), r.line, r.module));
            }
        }
        edges.insert(stem(p), used);
    }
    (edges, from_parent)
}

/// A circle in `edges`, as the names along it, if there is one.
fn circle(edges: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(at) = path.iter().position(|p| p == n) {
            let mut c = path[at..].to_vec();
            c.push(n.to_string());
            return Some(c);
        }
        if done.contains(n) {
            return None;
        }
        path.push(n.to_string());
        for m in edges.get(n).into_iter().flatten() {
            if let Some(c) = visit(m, edges, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(n.to_string());
        None
    }
    let mut done = BTreeSet::new();
    edges
        .keys()
        .find_map(|n| visit(n, edges, &mut Vec::new(), &mut done))
}

#[test]
fn the_messaging_core_and_the_nexus_server_import_no_circle() {
    for (dir, path) in [("net", "net"), ("nexus/server", "nexus::server")] {
        let (edges, from_parent) = siblings(dir, path);
        assert!(edges.len() > 5, "src/{dir} has its modules: {edges:?}");
        assert!(
            from_parent.is_empty(),
            "modules of src/{dir} take these from its mod.rs, which names them back (put them in a module of their own):\n{}",
            from_parent.join("\n")
        );
        if let Some(c) = circle(&edges) {
            panic!("the modules of src/{dir} import in a circle: {}", c.join(" -> "));
        }
    }
}

#[test]
fn a_circle_between_siblings_is_found() {
    let e = |pairs: &[(&str, &[&str])]| -> BTreeMap<String, BTreeSet<String>> {
        pairs
            .iter()
            .map(|(k, vs)| (k.to_string(), vs.iter().map(|v| v.to_string()).collect()))
            .collect()
    };
    assert_eq!(circle(&e(&[("a", &["b"]), ("b", &["c"]), ("c", &[])])), None);
    assert_eq!(
        circle(&e(&[("a", &["b"]), ("b", &["c"]), ("c", &["b"])])),
        Some(vec!["b".to_string(), "c".to_string(), "b".to_string()])
    );
}

#[test]
fn the_layers_table_is_read_row_by_row() {
    let text = "# A\n\n| x |\n|---|\n\n## Layers\n\ntext\n\n| layer | modules | what |\n|---|---|---|\n| 1 | `a`, `b` | the `c` |\n| 2 | `d` | d |\n\n| 9 | `z` | after the table |\n";
    assert_eq!(layer_table(text), [vec!["a", "b"], vec!["d"]]);
    let text = "## Layers\n\n| layer | modules | what |\n|---|---|---|\n| 1 | base: `a`, `b`; front end: `c` | the `x` |\n| 2 | `d` | d |\n";
    let want: BTreeMap<String, String> = [("a", "base"), ("b", "base"), ("c", "front end"), ("d", "")]
        .into_iter()
        .map(|(m, c)| (m.to_string(), c.to_string()))
        .collect();
    assert_eq!(column_table(text), want);
}
