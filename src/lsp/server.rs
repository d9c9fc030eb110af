//! The server's state — the open documents — and its handlers: one
//! message in, the messages to send back out. Nothing here reads standard
//! input or writes standard output, so tests and the fuzz target drive it
//! in-process ([`Server::handle`], then [`Server::flush`] for the
//! diagnostics of the documents that changed).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use lsp_server::{ErrorCode, Message, Notification, Request, RequestId, Response};
use lsp_types::notification::{
    DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, Notification as _, PublishDiagnostics,
};
use lsp_types::request::{
    Completion, DocumentSymbolRequest, Formatting, GotoDefinition, HoverRequest, Request as _, Shutdown,
};
use lsp_types::{
    CompletionList, CompletionOptions, CompletionParams, CompletionResponse, DocumentFormattingParams,
    DocumentSymbolParams, DocumentSymbolResponse, GotoDefinitionParams, GotoDefinitionResponse, Hover,
    HoverContents, HoverParams, HoverProviderCapability, Location, MarkupContent, MarkupKind, OneOf,
    Position, PublishDiagnosticsParams, Range, ServerCapabilities, TextDocumentSyncCapability,
    TextDocumentSyncKind, TextEdit, Uri,
};

use super::analysis::{Analysis, Target};
use super::lines::Lines;
use super::plain::PlainIndex;
use super::{completion, diagnostics, hover, symbols, uri};

/// What the server offers (sent in its answer to `initialize`).
pub fn capabilities() -> ServerCapabilities {
    ServerCapabilities {
        text_document_sync: Some(TextDocumentSyncCapability::Kind(TextDocumentSyncKind::FULL)),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        completion_provider: Some(CompletionOptions {
            trigger_characters: Some(vec![".".to_string()]),
            ..Default::default()
        }),
        document_symbol_provider: Some(OneOf::Left(true)),
        document_formatting_provider: Some(OneOf::Left(true)),
        ..Default::default()
    }
}

/// The most candidates one completion answer lists.
const MAX_COMPLETIONS: usize = 1000;

/// How a document is read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Language {
    Rsx,
    /// `.rbx`: plain Rascal, by the Robix host rules.
    Plain,
    /// `.rbxScript`: a Robix Pod GUI file, plain Rascal inside XML.
    PodScript,
}

/// One open document.
struct Document {
    uri: Uri,
    path: Option<PathBuf>,
    text: String,
    lines: Lines,
    language: Language,
    /// Built on first use after a change.
    analysis: Option<Analysis>,
    plain: Option<PlainIndex>,
}

impl Document {
    fn new(uri: Uri, text: String) -> Document {
        let path = uri::to_path(&uri);
        let name = uri.as_str().to_ascii_lowercase();
        let language = if name.ends_with(".rbxscript") {
            Language::PodScript
        } else if name.ends_with(".rbx") {
            Language::Plain
        } else {
            Language::Rsx
        };
        Document {
            lines: Lines::new(&text),
            uri,
            path,
            text,
            language,
            analysis: None,
            plain: None,
        }
    }

    fn set_text(&mut self, text: String) {
        self.lines = Lines::new(&text);
        self.text = text;
        self.analysis = None;
        self.plain = None;
    }

    fn offset(&self, pos: Position) -> usize {
        self.lines.offset(&self.text, pos)
    }

    /// The offset of a position on a line of the text (past the last
    /// line, nothing is there).
    fn offset_on_a_line(&self, pos: Position) -> Option<usize> {
        self.lines.line_range(&self.text, pos.line as usize)?;
        Some(self.offset(pos))
    }

    fn range(&self, start: usize, end: usize) -> Range {
        self.lines.range(&self.text, start, end)
    }
}

/// An error answer: its code and message.
type Failure = (ErrorCode, String);

/// The language server.
#[derive(Default)]
pub struct Server {
    docs: HashMap<String, Document>,
    /// Documents whose diagnostics are to be sent, in the order they changed.
    dirty: Vec<String>,
    /// Notifications to send with the next diagnostics (a closed
    /// document's cleared list).
    pending: Vec<Message>,
    shut_down: bool,
}

impl Server {
    pub fn new() -> Server {
        Server::default()
    }

    /// Handles one message from the client; the answers to send.
    pub fn handle(&mut self, msg: Message) -> Vec<Message> {
        match msg {
            Message::Request(req) => vec![Message::Response(self.request(req))],
            Message::Notification(n) => {
                self.notification(n);
                Vec::new()
            }
            Message::Response(_) => Vec::new(),
        }
    }

    /// The diagnostics of every document that changed since the last call.
    pub fn flush(&mut self) -> Vec<Message> {
        let mut out = std::mem::take(&mut self.pending);
        for key in std::mem::take(&mut self.dirty) {
            let Some(doc) = self.docs.get(&key) else { continue };
            let diagnostics = document_diagnostics(doc);
            let params = PublishDiagnosticsParams {
                uri: doc.uri.clone(),
                diagnostics,
                version: None,
            };
            out.push(Message::Notification(Notification::new(
                PublishDiagnostics::METHOD.to_string(),
                params,
            )));
        }
        out
    }

    fn request(&mut self, req: Request) -> Response {
        let id = req.id.clone();
        if self.shut_down {
            return error(id, (ErrorCode::InvalidRequest, "the server is shut down".into()));
        }
        let answer = match req.method.as_str() {
            HoverRequest::METHOD => self.answer::<HoverRequest>(req, Server::hover),
            GotoDefinition::METHOD => self.answer::<GotoDefinition>(req, Server::definition),
            Completion::METHOD => self.answer::<Completion>(req, Server::completion),
            DocumentSymbolRequest::METHOD => self.answer::<DocumentSymbolRequest>(req, Server::symbols),
            Formatting::METHOD => self.answer::<Formatting>(req, Server::format),
            Shutdown::METHOD => {
                self.shut_down = true;
                Ok(serde_json::Value::Null)
            }
            m => Err((ErrorCode::MethodNotFound, format!("unknown request {m}"))),
        };
        match answer {
            Ok(v) => Response::new_ok(id, v),
            Err(f) => error(id, f),
        }
    }

    /// Reads a request's parameters, runs its handler, writes its result.
    fn answer<R: lsp_types::request::Request>(
        &mut self,
        req: Request,
        f: fn(&mut Server, R::Params) -> Result<R::Result, Failure>,
    ) -> Result<serde_json::Value, Failure> {
        let params: R::Params = serde_json::from_value(req.params).map_err(|e| {
            (
                ErrorCode::InvalidParams,
                format!("invalid parameters for {}: {e}", R::METHOD),
            )
        })?;
        let result = f(self, params)?;
        serde_json::to_value(result).map_err(|e| (ErrorCode::InternalError, e.to_string()))
    }

    fn notification(&mut self, n: Notification) {
        match n.method.as_str() {
            DidOpenTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<lsp_types::DidOpenTextDocumentParams>(n.params) {
                    let key = p.text_document.uri.as_str().to_string();
                    self.docs.insert(
                        key.clone(),
                        Document::new(p.text_document.uri, p.text_document.text),
                    );
                    self.changed(key);
                }
            }
            DidChangeTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<lsp_types::DidChangeTextDocumentParams>(n.params) {
                    let key = p.text_document.uri.as_str().to_string();
                    let Some(doc) = self.docs.get_mut(&key) else {
                        return;
                    };
                    let mut text = std::mem::take(&mut doc.text);
                    for change in p.content_changes {
                        match change.range {
                            // Full sync is what the server asks for; a
                            // range is applied all the same.
                            Some(r) => {
                                let lines = Lines::new(&text);
                                let start = lines.offset(&text, r.start);
                                let end = lines.offset(&text, r.end).max(start);
                                text.replace_range(start..end, &change.text);
                            }
                            None => text = change.text,
                        }
                    }
                    doc.set_text(text);
                    self.changed(key);
                }
            }
            DidCloseTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<lsp_types::DidCloseTextDocumentParams>(n.params) {
                    let key = p.text_document.uri.as_str().to_string();
                    self.dirty.retain(|k| *k != key);
                    self.docs.remove(&key);
                    // Its diagnostics go with it: an empty list.
                    let params = PublishDiagnosticsParams {
                        uri: p.text_document.uri,
                        diagnostics: Vec::new(),
                        version: None,
                    };
                    self.pending.push(Message::Notification(Notification::new(
                        PublishDiagnostics::METHOD.to_string(),
                        params,
                    )));
                }
            }
            _ => {}
        }
    }

    fn changed(&mut self, key: String) {
        self.dirty.retain(|k| *k != key);
        self.dirty.push(key);
        // A document that imports this one sees its new text.
        for d in self.docs.values_mut() {
            d.analysis = None;
        }
    }

    fn doc(&self, uri: &Uri) -> Result<&Document, Failure> {
        self.docs.get(uri.as_str()).ok_or_else(|| {
            (
                ErrorCode::InvalidParams,
                format!("not an open document: {}", uri.as_str()),
            )
        })
    }

    /// The document, with its index built.
    fn indexed(&mut self, uri: &Uri) -> Result<&Document, Failure> {
        let key = uri.as_str();
        let doc = self.doc(uri)?;
        let needs = match doc.language {
            Language::Rsx => doc.analysis.is_none(),
            _ => doc.plain.is_none(),
        };
        if needs {
            let (analysis, plain) = {
                let docs = &self.docs;
                match doc.language {
                    Language::Rsx => {
                        let read = |p: &Path| read_file(docs, p);
                        (Some(Analysis::new(&doc.text, doc.path.as_deref(), &read)), None)
                    }
                    _ => (None, Some(PlainIndex::new(&doc.text))),
                }
            };
            if let Some(d) = self.docs.get_mut(key) {
                d.analysis = d.analysis.take().or(analysis);
                d.plain = d.plain.take().or(plain);
            }
        }
        self.doc(uri)
    }

    fn hover(&mut self, p: HoverParams) -> Result<Option<Hover>, Failure> {
        let uri = p.text_document_position_params.text_document.uri;
        let doc = self.indexed(&uri)?;
        let Some(offset) = doc.offset_on_a_line(p.text_document_position_params.position) else {
            return Ok(None);
        };
        let found = match (&doc.analysis, &doc.plain) {
            (Some(a), _) => hover::hover(a, offset),
            (_, Some(ix)) => ix.hover(&doc.text, offset),
            _ => None,
        };
        Ok(found.map(|(value, (start, end))| Hover {
            contents: HoverContents::Markup(MarkupContent {
                kind: MarkupKind::Markdown,
                value,
            }),
            range: Some(doc.range(start, end)),
        }))
    }

    fn definition(&mut self, p: GotoDefinitionParams) -> Result<Option<GotoDefinitionResponse>, Failure> {
        let uri = p.text_document_position_params.text_document.uri;
        let doc = self.indexed(&uri)?;
        let Some(offset) = doc.offset_on_a_line(p.text_document_position_params.position) else {
            return Ok(None);
        };
        let location = match (&doc.analysis, &doc.plain) {
            (Some(a), _) => match a.at(offset).map(|r| &r.target) {
                Some(Target::Def(id)) => a.defs.get(*id).and_then(|d| {
                    let file = d.name_span.file;
                    if file == a.file {
                        Some(Location {
                            uri: doc.uri.clone(),
                            range: doc.range(d.name_span.start as usize, d.name_span.end as usize),
                        })
                    } else {
                        let text = a.text(file);
                        let lines = Lines::new(text);
                        let path = a.sources.get(file).and_then(|f| f.path.clone())?;
                        Some(Location {
                            uri: uri::from_path(&path)?,
                            range: lines.range(text, d.name_span.start as usize, d.name_span.end as usize),
                        })
                    }
                }),
                Some(Target::File(path)) => uri::from_path(path).map(|uri| Location {
                    uri,
                    range: Range::default(),
                }),
                _ => None,
            },
            (_, Some(ix)) => ix.macro_at(offset).map(|m| Location {
                uri: doc.uri.clone(),
                range: doc.range(m.name_range.0, m.name_range.1),
            }),
            _ => None,
        };
        Ok(location.map(GotoDefinitionResponse::Scalar))
    }

    fn completion(&mut self, p: CompletionParams) -> Result<Option<CompletionResponse>, Failure> {
        let uri = p.text_document_position.text_document.uri;
        let doc = self.indexed(&uri)?;
        let offset = doc.offset(p.text_document_position.position);
        let mut items = match (&doc.analysis, &doc.plain) {
            (Some(a), _) => completion::completion(a, offset, &|s, e| doc.range(s, e)),
            (_, Some(ix)) => ix.completion(),
            _ => Vec::new(),
        };
        // The editor asks again as the word grows.
        let is_incomplete = items.len() > MAX_COMPLETIONS;
        items.truncate(MAX_COMPLETIONS);
        Ok(Some(CompletionResponse::List(CompletionList {
            is_incomplete,
            items,
        })))
    }

    fn symbols(&mut self, p: DocumentSymbolParams) -> Result<Option<DocumentSymbolResponse>, Failure> {
        let doc = self.indexed(&p.text_document.uri)?;
        let list = match (&doc.analysis, &doc.plain) {
            (Some(a), _) => symbols::symbols(a, &doc.lines),
            (_, Some(ix)) => ix.symbols(&doc.text, &doc.lines),
            _ => Vec::new(),
        };
        Ok(Some(DocumentSymbolResponse::Nested(list)))
    }

    /// `rsx fmt` of the document: one edit, the whole text, or none when
    /// it is formatted already. A document that does not parse is left as
    /// it is (its diagnostics say why).
    fn format(&mut self, p: DocumentFormattingParams) -> Result<Option<Vec<TextEdit>>, Failure> {
        let doc = self.doc(&p.text_document.uri)?;
        let kind = match doc.language {
            Language::Rsx => crate::fmt::Kind::Rsx,
            Language::Plain | Language::PodScript => crate::fmt::Kind::Rascal,
        };
        let Ok(formatted) = crate::fmt::format_source(&doc.text, kind) else {
            return Ok(None);
        };
        if formatted == doc.text {
            return Ok(Some(Vec::new()));
        }
        Ok(Some(vec![TextEdit {
            range: doc.range(0, doc.text.len()),
            new_text: formatted,
        }]))
    }
}

fn error(id: RequestId, (code, message): Failure) -> Response {
    Response::new_err(id, code as i32, message)
}

/// An imported file's text: the editor's if it is open, else the disk's.
fn read_file(docs: &HashMap<String, Document>, path: &Path) -> Option<String> {
    if let Some(d) = docs.values().find(|d| d.path.as_deref() == Some(path)) {
        return Some(d.text.clone());
    }
    std::fs::read_to_string(path).ok()
}

/// `rsx check`'s diagnostics of one document.
fn document_diagnostics(doc: &Document) -> Vec<lsp_types::Diagnostic> {
    let name = doc
        .path
        .as_ref()
        .map_or_else(|| doc.uri.as_str().to_string(), |p| p.display().to_string());
    match doc.language {
        Language::Rsx | Language::Plain => {
            let checked = diagnostics::check(
                &name,
                doc.path.as_deref(),
                &doc.text,
                doc.language == Language::Plain,
            );
            diagnostics::to_lsp(&checked, &doc.text, &doc.lines)
        }
        Language::PodScript => match crate::rascal::file::read_pod_script(&doc.text) {
            // The script's positions are inside the XML where its text
            // stands as it is; elsewhere (escaped text) at the start.
            Ok(script) => {
                let checked = diagnostics::check(&name, None, &script.text, true);
                let shift = doc.text.find(&script.text);
                let inner = Lines::new(&script.text);
                let mut list = diagnostics::to_lsp(&checked, &script.text, &inner);
                for d in &mut list {
                    d.range = match (shift, checked.diags.first().and_then(|x| x.span)) {
                        (Some(at), Some(s)) => doc.range(at + s.start as usize, at + s.end as usize),
                        _ => Range::default(),
                    };
                }
                list
            }
            Err(e) => vec![lsp_types::Diagnostic {
                message: format!("cannot read this as a Robix pod script: {e}"),
                source: Some("rsx".into()),
                severity: Some(lsp_types::DiagnosticSeverity::ERROR),
                ..Default::default()
            }],
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::{json, Value};

    fn notify(s: &mut Server, method: &str, params: Value) {
        s.handle(Message::Notification(Notification::new(
            method.to_string(),
            params,
        )));
    }

    fn open(s: &mut Server, uri: &str, text: &str) {
        notify(
            s,
            "textDocument/didOpen",
            json!({"textDocument": {"uri": uri, "languageId": "rsx", "version": 1, "text": text}}),
        );
    }

    fn call(s: &mut Server, method: &str, params: Value) -> Value {
        let out = s.handle(Message::Request(Request::new(
            RequestId::from(1),
            method.to_string(),
            params,
        )));
        match out.as_slice() {
            [Message::Response(r)] => match &r.response_result {
                Ok(v) => v.clone(),
                Err(e) => json!({"error": e.code}),
            },
            other => panic!("one response: {other:?}"),
        }
    }

    /// The diagnostics published by a flush, by URI.
    fn published(s: &mut Server) -> Vec<(String, Value)> {
        s.flush()
            .into_iter()
            .filter_map(|m| match m {
                Message::Notification(n) => Some((
                    n.params["uri"].as_str().unwrap_or("").to_string(),
                    n.params["diagnostics"].clone(),
                )),
                _ => None,
            })
            .collect()
    }

    fn at(uri: &str, line: u32, character: u32) -> Value {
        json!({"textDocument": {"uri": uri}, "position": {"line": line, "character": character}})
    }

    #[test]
    fn ranged_changes_closing_and_one_check_per_burst() {
        let mut s = Server::new();
        let uri = "untitled:a.rsx";
        open(&mut s, uri, "let x = 1\nprint(y)\n");
        // Two edits before the flush: one check, of the last text.
        notify(
            &mut s,
            "textDocument/didChange",
            json!({"textDocument": {"uri": uri, "version": 2}, "contentChanges": [
                {"range": {"start": {"line": 1, "character": 6}, "end": {"line": 1, "character": 7}}, "text": "z"}
            ]}),
        );
        notify(
            &mut s,
            "textDocument/didChange",
            json!({"textDocument": {"uri": uri, "version": 3}, "contentChanges": [
                {"range": {"start": {"line": 1, "character": 6}, "end": {"line": 1, "character": 7}}, "text": "x"}
            ]}),
        );
        assert_eq!(published(&mut s), [(uri.to_string(), json!([]))]);
        assert!(published(&mut s).is_empty());
        notify(
            &mut s,
            "textDocument/didClose",
            json!({"textDocument": {"uri": uri}}),
        );
        assert_eq!(published(&mut s), [(uri.to_string(), json!([]))]);
        assert_eq!(
            call(&mut s, "textDocument/hover", at(uri, 0, 4)),
            json!({"error": -32602})
        );
    }

    #[test]
    fn an_error_in_an_imported_file_is_shown_on_the_import() {
        let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
        let lib = dir.path().join("lib.rsx");
        std::fs::write(&lib, "func twice(x)\n  return 2 *\nend\n").unwrap_or_else(|e| panic!("{e}"));
        let main = dir.path().join("main.rsx");
        let uri = uri::from_path(&main)
            .map(|u| u.as_str().to_string())
            .unwrap_or_default();
        let mut s = Server::new();
        open(&mut s, &uri, "let a = 1\nimport \"lib.rsx\"\nprint(twice(a))\n");
        let list = published(&mut s);
        let diags = list[0].1.as_array().cloned().unwrap_or_default();
        assert!(!diags.is_empty());
        let d = &diags[0];
        assert_eq!(d["range"]["start"]["line"], 1);
        assert!(
            d["message"]
                .as_str()
                .is_some_and(|m| m.starts_with("in lib.rsx: ")),
            "{d}"
        );
        let related = &d["relatedInformation"][0]["location"];
        assert_eq!(
            related["uri"],
            uri::from_path(&lib)
                .map(|u| u.as_str().to_string())
                .unwrap_or_default()
        );
        assert_eq!(related["range"]["start"]["line"], 2);
    }

    #[test]
    fn plain_rascal_documents() {
        let mut s = Server::new();
        let uri = "untitled:arm.rbx";
        let text = "# Nod twice.\nmacro nod; move 2 by 100; end\nnod 2\nwait x\n";
        open(&mut s, uri, text);
        let list = published(&mut s);
        let d = &list[0].1[0];
        assert!(
            d["message"]
                .as_str()
                .is_some_and(|m| m.contains("Robix error 101")),
            "{d}"
        );
        assert_eq!(d["range"]["start"], json!({"line": 3, "character": 5}));
        let def = call(&mut s, "textDocument/definition", at(uri, 2, 1));
        assert_eq!(def["range"]["start"], json!({"line": 1, "character": 6}));
        let hover = call(&mut s, "textDocument/hover", at(uri, 2, 1));
        assert_eq!(
            hover["contents"]["value"],
            "```rascal\nmacro nod\n```\n\nNod twice."
        );
        let symbols = call(
            &mut s,
            "textDocument/documentSymbol",
            json!({"textDocument": {"uri": uri}}),
        );
        assert_eq!(symbols[0]["name"], "nod");
        let items = call(&mut s, "textDocument/completion", at(uri, 3, 0));
        let labels: Vec<&str> = items["items"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|i| i["label"].as_str())
            .collect();
        assert!(
            labels.contains(&"nod") && labels.contains(&"maxspd"),
            "{labels:?}"
        );
        // Formatting leaves plain Rascal as it is.
        let edits = call(
            &mut s,
            "textDocument/formatting",
            json!({"textDocument": {"uri": uri}, "options": {"tabSize": 2, "insertSpaces": true}}),
        );
        assert_eq!(edits, json!([]));
    }

    #[test]
    fn a_plain_script_that_would_run_for_ages_is_checked_for_a_few_seconds() {
        let mut s = Server::new();
        let text = "macro a; move 1 to 10; move 1 to 0; end\nmacro b; a 1000000; end\nb 1000000\n";
        open(&mut s, "untitled:long.rbx", text);
        let t = std::time::Instant::now();
        assert_eq!(published(&mut s)[0].1, json!([]));
        let took = t.elapsed();
        assert!(took < PLAIN_LIMIT_FOR_TESTS, "{took:?}");
        assert!(
            took >= std::time::Duration::from_secs(2),
            "the walk really was long: {took:?}"
        );
    }

    const PLAIN_LIMIT_FOR_TESTS: std::time::Duration = std::time::Duration::from_secs(20);

    #[test]
    fn after_shutdown_requests_are_refused() {
        let mut s = Server::new();
        assert_eq!(call(&mut s, "shutdown", Value::Null), Value::Null);
        assert_eq!(
            call(&mut s, "textDocument/hover", at("untitled:x.rsx", 0, 0)),
            json!({"error": -32600})
        );
    }
}
