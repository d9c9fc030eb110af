//! Hover: what the name under the cursor is. A builtin, a standard-library
//! member or module and a Rascal command show their signature and the
//! first paragraph of their documentation ([`super::docs`]); a function
//! its signature (`func area(w, h)`) and the comment above it; a macro
//! likewise; a variable, constant or loop variable its declaration; a
//! parameter its function.

use super::analysis::{Analysis, Def, DefKind, Target};
use super::docs::{self, Doc};

/// The Markdown hover shows at byte `offset` of the document, if any.
pub fn hover(a: &Analysis, offset: usize) -> Option<(String, (usize, usize))> {
    let Some(r) = a.at(offset) else {
        return command_at(a.text(a.file), offset);
    };
    let range = (r.span.start as usize, r.span.end as usize);
    let ix = docs::index();
    let text = match &r.target {
        Target::Def(id) => def_hover(a, *id)?,
        Target::Builtin(name) => render(ix.builtins.get(name)?),
        Target::Member { module, member } => match ix.members.get(&(module.clone(), member.clone())) {
            Some(d) => render(d),
            None => format!("```rsx\n{module}.{member}\n```"),
        },
        Target::File(path) => format!("```rsx\nimport \"{}\"\n```", path.display()),
    };
    Some((text, range))
}

fn render(d: &Doc) -> String {
    if d.text.is_empty() {
        format!("```rsx\n{}\n```", d.signature)
    } else {
        format!("```rsx\n{}\n```\n\n{}", d.signature, d.text)
    }
}

/// The signature of a function: `func area(w, h)` as spelled.
pub fn signature(a: &Analysis, d: &Def) -> String {
    let text = a.text(d.name_span.file);
    let name = a.spelled(d.name_span);
    match d.kind {
        DefKind::Func => {
            // The parameters as spelled: the text between the brackets.
            let after = text
                .get(d.name_span.end as usize..d.decl.end as usize)
                .unwrap_or("")
                .trim_start();
            let params = after
                .strip_prefix('(')
                .and_then(|p| p.split(')').next())
                .map(|p| p.split(',').map(str::trim).collect::<Vec<_>>().join(", "))
                .unwrap_or_else(|| d.params.join(", "));
            format!("func {name}({params})")
        }
        DefKind::Macro => format!("macro {name}"),
        DefKind::Module => format!("import {name}"),
        DefKind::CatchVar => format!("catch {name}"),
        _ => first_line(text.get(d.decl.range()).unwrap_or(name)),
    }
}

fn first_line(s: &str) -> String {
    let line = s.lines().next().unwrap_or("").trim_end();
    match line.char_indices().nth(200) {
        Some((i, _)) => format!("{}…", line.get(..i).unwrap_or(line)),
        None => line.to_string(),
    }
}

fn def_hover(a: &Analysis, id: usize) -> Option<String> {
    let d = a.defs.get(id)?;
    match d.kind {
        DefKind::Module => Some(render(docs::index().modules.get(&d.name)?)),
        DefKind::Param => {
            let owner = d
                .owner
                .and_then(|o| a.defs.get(o))
                .map_or_else(|| "func (…)".to_string(), |f| signature(a, f));
            Some(format!(
                "```rsx\n{owner}\n```\n\nparameter `{}`",
                a.spelled(d.name_span)
            ))
        }
        _ => {
            let mut out = format!("```rsx\n{}\n```", signature(a, d));
            let doc = docs::comment_above(a.text(d.name_span.file), d.decl.start as usize);
            if !doc.is_empty() {
                out.push_str("\n\n");
                out.push_str(&doc);
            }
            if d.name_span.file != a.file {
                out.push_str(&format!("\n\nfrom {}", a.sources.name(d.name_span.file)));
            }
            Some(out)
        }
    }
}

/// A Rascal command word under the cursor (`move`, `maxspd`, `wait`…),
/// outside comments and strings.
pub fn command_at(text: &str, offset: usize) -> Option<(String, (usize, usize))> {
    let (start, end) = word_at(text, offset)?;
    let line_start = text.get(..start)?.rfind(['\n', '\r']).map_or(0, |i| i + 1);
    if crate::complete::in_comment_or_string(text.get(line_start..start)?) {
        return None;
    }
    let word = text.get(start..end)?.to_ascii_lowercase();
    let d = docs::index().commands.get(&word)?;
    Some((render(d), (start, end)))
}

/// The word (letters, digits, `_`) around byte `offset`.
pub fn word_at(text: &str, offset: usize) -> Option<(usize, usize)> {
    let is_word = |c: char| c.is_alphanumeric() || c == '_';
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = text.get(..offset)?;
    let after = text.get(offset..)?;
    let start = before
        .char_indices()
        .rev()
        .take_while(|(_, c)| is_word(*c))
        .last()
        .map_or(offset, |(i, _)| i);
    let end = offset + after.find(|c: char| !is_word(c)).unwrap_or(after.len());
    (start < end).then_some((start, end))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn hover_at(text: &str, word: &str) -> String {
        let a = Analysis::new(text, None, &|_| None);
        let at = text.find(word).unwrap_or(0) + 1;
        hover(&a, at).map(|h| h.0).unwrap_or_default()
    }

    #[test]
    fn user_functions_variables_and_parameters() {
        let text = "# The area of a rectangle.\nfunc area(w, h)\n  return w * h\nend\nlet Speed = area(2, 3)\nprint(speed)\n";
        assert_eq!(
            hover_at(text, "area(2"),
            "```rsx\nfunc area(w, h)\n```\n\nThe area of a rectangle."
        );
        assert_eq!(hover_at(text, "speed)"), "```rsx\nlet Speed = area(2, 3)\n```");
        assert_eq!(
            hover_at(text, "h\nend"),
            "```rsx\nfunc area(w, h)\n```\n\nparameter `h`"
        );
    }

    #[test]
    fn builtins_members_modules_and_commands() {
        let text =
            "import msg\nmsg.send(\"A1\", \"go\", 1)\nprint(len([1]))\nmaxspd all 50\n# move is a word\n";
        assert!(hover_at(text, "len").starts_with("```rsx\nlen(x)\n```\n\ncharacters of a string"));
        assert_eq!(
            hover_at(text, "send"),
            "```rsx\nmsg.send(to, kind, data)\n```\n\none robot"
        );
        assert!(hover_at(text, "msg.").starts_with("```rsx\nimport msg\n```\n\nmsg — messages"));
        assert!(hover_at(text, "maxspd").starts_with("```rsx\nmaxspd LIST N\n```\n\nthe motion profile"));
        // Not in a comment.
        assert_eq!(hover_at(text, "move"), "");
    }

    #[test]
    fn a_function_of_an_imported_file() {
        let text = "import \"lib.rsx\"\nprint(twice(2))\n";
        let lib = "# Twice x.\nfunc twice(x) return 2 * x end\n";
        let a = Analysis::new(text, Some(Path::new("/p/main.rsx")), &|_| Some(lib.to_string()));
        let at = text.find("twice").unwrap_or(0);
        let h = hover(&a, at).map(|h| h.0).unwrap_or_default();
        assert_eq!(h, "```rsx\nfunc twice(x)\n```\n\nTwice x.\n\nfrom /p/lib.rsx");
    }
}
