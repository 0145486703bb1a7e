//! `inbetween lsp`: the language server, over stdio (JSON-RPC with `Content-Length` headers). The
//! transport only: documents are checked with `inbetween::check`, the code path of `inbetween check`,
//! and questions are answered by `inbetween::ide`; this file converts byte offsets to the protocol's
//! UTF-16 positions and back.
//!
//! `workspace/executeCommand` [`PREVIEW`] (argument: an open document's URI) serves the film of that
//! document's unsaved text in a browser, as `inbetween serve` serves a file (`super::serve::Preview`),
//! and answers the page's URL; every change to the document is pushed to it at once. The custom
//! notification [`CURSOR`] (`textDocument` and `position`, as a position request takes them) cues the
//! preview to the frame of the key or control frame at the cursor; a click on a stroke in the page asks
//! the editor to show its source (`window/showDocument`).
//!
//! Diagnostics are debounced: a change marks its document dirty, and the document is checked once no
//! message has come for [`DEBOUNCE`] (a burst of keystrokes is checked once), at the latest
//! [`MAX_DELAY`] after its first unchecked change, and at once when a request needs its answers.

use super::serve::{Hit, Preview, Serving};
use inbetween::diag::{Diagnostic, LineIndex, Severity, Span};
use inbetween::ide::{self, Analysis, CompletionKind, NameKind};
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, Response};
use lsp_types as lsp;
use lsp_types::notification::Notification as _;
use lsp_types::request::Request as _;
use std::collections::HashMap;
use std::process::ExitCode;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Quiet time after a change before its document is checked.
const DEBOUNCE: Duration = Duration::from_millis(15);
/// The longest a changed document waits for its diagnostics while changes keep coming.
const MAX_DELAY: Duration = Duration::from_millis(150);

/// Run the language server on stdin and stdout (for editors; see editors/ in the repository)
#[derive(clap::Args)]
#[command(
    after_help = "Speaks the Language Server Protocol on stdin/stdout: diagnostics as you type, \
    go to definition, references, hover, completion, outline and formatting for .dope files."
)]
pub struct Args {
    /// Accepted for editors that pass it; stdio is the only transport
    #[arg(long)]
    stdio: bool,
}

pub fn run(_: Args) -> ExitCode {
    let (connection, io) = Connection::stdio();
    let code = match serve(&connection) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: language server: {e}");
            ExitCode::from(super::scene::EXIT_USAGE)
        }
    };
    drop(connection);
    // The reader thread ends with stdin; a broken pipe there changes nothing any more.
    let _ = io.join();
    code
}

/// The command that serves a document's preview and answers its URL.
pub const PREVIEW: &str = "inbetween.preview";
/// The notification by which an editor says where its cursor is (the preview seeks to its key).
pub const CURSOR: &str = "inbetween/cursor";

/// The capabilities the server announces.
fn capabilities() -> lsp::ServerCapabilities {
    lsp::ServerCapabilities {
        text_document_sync: Some(lsp::TextDocumentSyncCapability::Kind(lsp::TextDocumentSyncKind::FULL)),
        definition_provider: Some(lsp::OneOf::Left(true)),
        references_provider: Some(lsp::OneOf::Left(true)),
        hover_provider: Some(lsp::HoverProviderCapability::Simple(true)),
        completion_provider: Some(lsp::CompletionOptions::default()),
        document_symbol_provider: Some(lsp::OneOf::Left(true)),
        document_formatting_provider: Some(lsp::OneOf::Left(true)),
        execute_command_provider: Some(lsp::ExecuteCommandOptions {
            commands: vec![PREVIEW.to_string()],
            ..Default::default()
        }),
        ..Default::default()
    }
}

/// An open document and what was worked out from it.
struct Doc {
    uri: lsp::Uri,
    text: String,
    lines: LineIndex,
    analysis: Analysis,
    /// When the first change not yet checked came, and the last one.
    dirty: Option<(Instant, Instant)>,
}

impl Doc {
    fn new(uri: lsp::Uri, text: String) -> Self {
        Doc {
            uri,
            lines: LineIndex::new(&text),
            text,
            analysis: Analysis::default(),
            dirty: Some((Instant::now(), Instant::now())),
        }
    }

    fn range(&self, span: Span) -> lsp::Range {
        let (sl, sc) = self.lines.utf16_position(&self.text, span.start as usize);
        let (el, ec) = self.lines.utf16_position(&self.text, span.end as usize);
        lsp::Range::new(lsp::Position::new(sl, sc), lsp::Position::new(el, ec))
    }

    fn offset(&self, p: lsp::Position) -> usize {
        self.lines.utf16_offset(&self.text, p.line, p.character)
    }

    fn location(&self, span: Span) -> lsp::Location {
        lsp::Location::new(self.uri.clone(), self.range(span))
    }

    /// Checks the text, re-indexes it and returns its diagnostics for the client.
    fn check(&mut self) -> lsp::PublishDiagnosticsParams {
        // A document saved as a file reads what it includes and imports from beside it.
        let checked = match self.uri.as_str().strip_prefix("file://").filter(|p| !p.contains('%')) {
            Some(path) => inbetween::check_source_or_fragment(
                &inbetween::FileLoader,
                std::path::Path::new(path),
                &self.text,
                super::scene::allowed(),
            )
            .unwrap_or_else(|_| inbetween::check(self.uri.as_str(), &self.text)),
            None => inbetween::check(self.uri.as_str(), &self.text),
        };
        let mut analysis = Analysis::with_artwork(&checked.ast, checked.sheet.as_ref(), &checked.artwork);
        // While the scene does not check, its SVG drawings are those the last check found.
        analysis.remember(&self.analysis);
        self.analysis = analysis;
        self.dirty = None;
        // Positions are this document's: what is about an included file is shown when that file is open.
        let diagnostics = checked
            .diagnostics
            .iter()
            .filter(|d| d.span.file.0 == 0)
            .map(|d| self.diagnostic(d))
            .collect();
        lsp::PublishDiagnosticsParams::new(self.uri.clone(), diagnostics, None)
    }

    fn diagnostic(&self, d: &Diagnostic) -> lsp::Diagnostic {
        let mut related: Vec<lsp::DiagnosticRelatedInformation> = d
            .related
            .iter()
            .filter(|(span, _)| span.file.0 == 0)
            .map(|(span, label)| lsp::DiagnosticRelatedInformation {
                location: self.location(*span),
                message: label.clone(),
            })
            .collect();
        related.extend(d.hints.iter().map(|h| lsp::DiagnosticRelatedInformation {
            location: self.location(d.span),
            message: format!("hint: {h}"),
        }));
        let message = if d.label.is_empty() {
            d.message.clone()
        } else {
            format!("{}\n{}", d.message, d.label)
        };
        lsp::Diagnostic {
            range: self.range(d.span),
            severity: Some(match d.severity {
                Severity::Error => lsp::DiagnosticSeverity::ERROR,
                Severity::Warning => lsp::DiagnosticSeverity::WARNING,
            }),
            source: Some("inbetween".into()),
            message,
            related_information: (!related.is_empty()).then_some(related),
            ..Default::default()
        }
    }
}

struct Server<'c> {
    connection: &'c Connection,
    docs: HashMap<String, Doc>,
    /// The previews served, by document (stopped when it closes).
    previews: HashMap<String, Preview>,
}

type Failure = Box<dyn std::error::Error + Send + Sync>;

fn serve(connection: &Connection) -> Result<(), Failure> {
    let caps = serde_json::to_value(capabilities())?;
    connection.initialize(caps)?;
    let mut server = Server {
        connection,
        docs: HashMap::new(),
        previews: HashMap::new(),
    };
    loop {
        let message = match server.next_deadline() {
            None => match connection.receiver.recv() {
                Ok(m) => m,
                Err(_) => return Ok(()),
            },
            Some(deadline) => {
                match connection
                    .receiver
                    .recv_timeout(deadline.saturating_duration_since(Instant::now()))
                {
                    Ok(m) => m,
                    Err(e) if e.is_timeout() => {
                        server.publish_due()?;
                        continue;
                    }
                    Err(_) => return Ok(()),
                }
            }
        };
        match message {
            Message::Request(req) => {
                if connection.handle_shutdown(&req)? {
                    return Ok(());
                }
                server.request(req)?;
            }
            Message::Notification(n) => server.notification(n)?,
            Message::Response(_) => {}
        }
    }
}

impl Server<'_> {
    /// When the next dirty document is due for checking.
    fn next_deadline(&self) -> Option<Instant> {
        self.docs
            .values()
            .filter_map(|d| d.dirty)
            .map(|(first, last)| (last + DEBOUNCE).min(first + MAX_DELAY))
            .min()
    }

    fn publish_due(&mut self) -> Result<(), Failure> {
        let now = Instant::now();
        let due: Vec<String> = self
            .docs
            .iter()
            .filter(|(_, d)| {
                d.dirty
                    .is_some_and(|(first, last)| now >= (last + DEBOUNCE).min(first + MAX_DELAY))
            })
            .map(|(k, _)| k.clone())
            .collect();
        for key in due {
            self.refresh(&key)?;
        }
        Ok(())
    }

    /// Checks a document now and publishes its diagnostics.
    fn refresh(&mut self, key: &str) -> Result<(), Failure> {
        let Some(doc) = self.docs.get_mut(key) else {
            return Ok(());
        };
        let params = doc.check();
        self.notify::<lsp::notification::PublishDiagnostics>(params)
    }

    fn notify<N: lsp::notification::Notification>(&self, params: N::Params) -> Result<(), Failure> {
        let n = Notification::new(N::METHOD.to_string(), params);
        self.connection.sender.send(Message::Notification(n))?;
        Ok(())
    }

    fn notification(&mut self, n: Notification) -> Result<(), Failure> {
        match n.method.as_str() {
            lsp::notification::DidOpenTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<lsp::DidOpenTextDocumentParams>(n.params) {
                    let key = p.text_document.uri.as_str().to_string();
                    self.docs
                        .insert(key, Doc::new(p.text_document.uri, p.text_document.text));
                }
            }
            lsp::notification::DidChangeTextDocument::METHOD => {
                let Ok(p) = serde_json::from_value::<lsp::DidChangeTextDocumentParams>(n.params) else {
                    return Ok(());
                };
                if let Some(doc) = self.docs.get_mut(p.text_document.uri.as_str()) {
                    for change in p.content_changes {
                        match change.range {
                            None => doc.text = change.text,
                            Some(r) => {
                                let start = doc.offset(r.start);
                                let end = doc.offset(r.end).max(start);
                                doc.text.replace_range(start..end, &change.text);
                            }
                        }
                        doc.lines = LineIndex::new(&doc.text);
                    }
                    if let Some(preview) = self.previews.get(p.text_document.uri.as_str()) {
                        preview.push(doc.text.clone());
                    }
                    let now = Instant::now();
                    doc.dirty = Some((doc.dirty.map_or(now, |(first, _)| first), now));
                }
            }
            lsp::notification::DidCloseTextDocument::METHOD => {
                let Ok(p) = serde_json::from_value::<lsp::DidCloseTextDocumentParams>(n.params) else {
                    return Ok(());
                };
                self.previews.remove(p.text_document.uri.as_str());
                if let Some(doc) = self.docs.remove(p.text_document.uri.as_str()) {
                    self.notify::<lsp::notification::PublishDiagnostics>(lsp::PublishDiagnosticsParams::new(
                        doc.uri,
                        Vec::new(),
                        None,
                    ))?;
                }
            }
            CURSOR => {
                let Ok(p) = serde_json::from_value::<lsp::TextDocumentPositionParams>(n.params) else {
                    return Ok(());
                };
                let key = p.text_document.uri.as_str();
                if !self.previews.contains_key(key) {
                    return Ok(());
                }
                let Ok(doc) = self.doc(&p.text_document.uri) else {
                    return Ok(());
                };
                let frame = doc.analysis.frame_at(&doc.text, doc.offset(p.position));
                if let (Some(frame), Some(preview)) = (frame, self.previews.get(key)) {
                    preview.cue(frame);
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// The URL of the preview of the open document `uri`, served from its text now if it has none.
    fn preview(&mut self, uri: &lsp::Uri) -> Result<String, (ErrorCode, String)> {
        let key = uri.as_str();
        if let Some(preview) = self.previews.get(key) {
            return Ok(preview.url.clone());
        }
        let Some(doc) = self.docs.get(key) else {
            return Err((ErrorCode::InvalidParams, format!("`{key}` is not open")));
        };
        let scene = scene_path(uri);
        let serving = Serving {
            host: std::net::IpAddr::V4(std::net::Ipv4Addr::LOCALHOST),
            port: 0,
            cache: 256 << 20,
            quiet: true,
            reveal: Some(self.reveal(uri.clone(), scene.clone())),
        };
        let preview =
            Preview::start(scene, Some(doc.text.clone()), serving).map_err(|why| (ErrorCode::InternalError, why))?;
        let url = preview.url.clone();
        self.previews.insert(key.to_string(), preview);
        Ok(url)
    }

    /// What a click in the preview of `uri` (checked as `scene`) does: asks the editor to show the
    /// source of the stroke or fill clicked, selected.
    fn reveal(&self, uri: lsp::Uri, scene: std::path::PathBuf) -> super::serve::Reveal {
        let sender = self.connection.sender.clone();
        let asked = AtomicU64::new(0);
        Box::new(move |hit: &Hit| {
            let target = if std::path::Path::new(&hit.file) == scene {
                Some(uri.clone())
            } else {
                file_uri(std::path::Path::new(&hit.file))
            };
            let Some(target) = target else {
                return;
            };
            let ((sl, sc), (el, ec)) = hit.range;
            let params = lsp::ShowDocumentParams {
                uri: target,
                external: Some(false),
                take_focus: Some(true),
                selection: Some(lsp::Range::new(lsp::Position::new(sl, sc), lsp::Position::new(el, ec))),
            };
            let id = format!("inbetween-show-{}", asked.fetch_add(1, Ordering::Relaxed));
            let request = Request::new(id.into(), lsp::request::ShowDocument::METHOD.to_string(), params);
            // The editor's answer is not waited for: the page has named the stroke already.
            let _ = sender.send(Message::Request(request));
        })
    }

    fn request(&mut self, req: Request) -> Result<(), Failure> {
        let id = req.id.clone();
        let result = self.answer(&req);
        let response = match result {
            Ok(value) => Response {
                id,
                response_result: Ok(value),
            },
            Err((code, message)) => Response::new_err(id, code as i32, message),
        };
        self.connection.sender.send(Message::Response(response))?;
        Ok(())
    }

    /// The document a request is about, checked if it changed since.
    fn doc(&mut self, uri: &lsp::Uri) -> Result<&Doc, (ErrorCode, String)> {
        let key = uri.as_str();
        if self.docs.get(key).is_some_and(|d| d.dirty.is_some()) {
            self.refresh(key)
                .map_err(|e| (ErrorCode::InternalError, e.to_string()))?;
        }
        self.docs
            .get(key)
            .ok_or_else(|| (ErrorCode::InvalidParams, format!("`{key}` is not open")))
    }

    fn answer(&mut self, req: &Request) -> Result<serde_json::Value, (ErrorCode, String)> {
        fn params<P: serde::de::DeserializeOwned>(req: &Request) -> Result<P, (ErrorCode, String)> {
            serde_json::from_value(req.params.clone()).map_err(|e| (ErrorCode::InvalidParams, e.to_string()))
        }
        fn json<T: serde::Serialize>(value: T) -> Result<serde_json::Value, (ErrorCode, String)> {
            serde_json::to_value(value).map_err(|e| (ErrorCode::InternalError, e.to_string()))
        }
        match req.method.as_str() {
            lsp::request::GotoDefinition::METHOD => {
                let p: lsp::GotoDefinitionParams = params(req)?;
                let at = &p.text_document_position_params;
                let doc = self.doc(&at.text_document.uri)?;
                let offset = doc.offset(at.position);
                let found = doc.analysis.definition(offset).map(|span| doc.location(span));
                // A drawing taken from SVG is defined twice: at its `from` line, then its element in the file.
                let element = doc
                    .analysis
                    .artwork_element(offset)
                    .and_then(|(file, at)| element(file, at));
                json(found.map(|scene| match element {
                    Some(svg) => lsp::GotoDefinitionResponse::Array(vec![scene, svg]),
                    None => lsp::GotoDefinitionResponse::Scalar(scene),
                }))
            }
            lsp::request::References::METHOD => {
                let p: lsp::ReferenceParams = params(req)?;
                let at = &p.text_document_position;
                let doc = self.doc(&at.text_document.uri)?;
                let spans = doc
                    .analysis
                    .references(doc.offset(at.position), p.context.include_declaration);
                json(spans.into_iter().map(|s| doc.location(s)).collect::<Vec<_>>())
            }
            lsp::request::HoverRequest::METHOD => {
                let p: lsp::HoverParams = params(req)?;
                let at = &p.text_document_position_params;
                let doc = self.doc(&at.text_document.uri)?;
                json(
                    doc.analysis
                        .hover(doc.offset(at.position))
                        .map(|(span, text)| lsp::Hover {
                            contents: lsp::HoverContents::Markup(lsp::MarkupContent {
                                kind: lsp::MarkupKind::Markdown,
                                value: text,
                            }),
                            range: Some(doc.range(span)),
                        }),
                )
            }
            lsp::request::Completion::METHOD => {
                let p: lsp::CompletionParams = params(req)?;
                let at = &p.text_document_position;
                let doc = self.doc(&at.text_document.uri)?;
                let items: Vec<lsp::CompletionItem> = doc
                    .analysis
                    .completions(&doc.text, doc.offset(at.position))
                    .into_iter()
                    .map(|c| lsp::CompletionItem {
                        kind: Some(match c.kind {
                            CompletionKind::Keyword => lsp::CompletionItemKind::KEYWORD,
                            CompletionKind::Law => lsp::CompletionItemKind::FUNCTION,
                            CompletionKind::Name(k) => completion_kind(k),
                        }),
                        detail: Some(c.detail),
                        label: c.label,
                        ..Default::default()
                    })
                    .collect();
                json(lsp::CompletionResponse::Array(items))
            }
            lsp::request::DocumentSymbolRequest::METHOD => {
                let p: lsp::DocumentSymbolParams = params(req)?;
                let doc = self.doc(&p.text_document.uri)?;
                let symbols: Vec<lsp::DocumentSymbol> =
                    doc.analysis.symbols().iter().map(|s| document_symbol(doc, s)).collect();
                json(lsp::DocumentSymbolResponse::Nested(symbols))
            }
            lsp::request::Formatting::METHOD => {
                let p: lsp::DocumentFormattingParams = params(req)?;
                let doc = self.doc(&p.text_document.uri)?;
                // A scene with syntax errors is left alone (its diagnostics say why): no edits.
                let edits = inbetween::syntax::format(inbetween::diag::FileId(0), &doc.text)
                    .ok()
                    .map(|formatted| {
                        if formatted == doc.text {
                            Vec::new()
                        } else {
                            let whole = Span::new(inbetween::diag::FileId(0), 0, doc.text.len());
                            vec![lsp::TextEdit::new(doc.range(whole), formatted)]
                        }
                    });
                json(edits)
            }
            lsp::request::ExecuteCommand::METHOD => {
                let p: lsp::ExecuteCommandParams = params(req)?;
                if p.command != PREVIEW {
                    return Err((ErrorCode::InvalidParams, format!("no command `{}`", p.command)));
                }
                let uri = p
                    .arguments
                    .first()
                    .and_then(|a| a.as_str())
                    .and_then(|a| a.parse::<lsp::Uri>().ok())
                    .ok_or_else(|| {
                        (
                            ErrorCode::InvalidParams,
                            format!("`{PREVIEW}` takes one argument: the URI of an open document"),
                        )
                    })?;
                json(self.preview(&uri)?)
            }
            other => Err((ErrorCode::MethodNotFound, format!("`{other}` is not supported"))),
        }
    }
}

/// The location of an element's start tag at `(line, column)` (from 1) of an SVG file; `None` for a
/// path that is not absolute UTF-8.
fn element(file: &std::path::Path, (line, column): (u32, u32)) -> Option<lsp::Location> {
    let at = lsp::Position::new(line.saturating_sub(1), column.saturating_sub(1));
    Some(lsp::Location::new(file_uri(file)?, lsp::Range::new(at, at)))
}

/// The `file:` URI of an absolute UTF-8 path.
fn file_uri(file: &std::path::Path) -> Option<lsp::Uri> {
    let path = file.to_str().filter(|p| p.starts_with('/'))?;
    let mut uri = String::from("file://");
    for byte in path.bytes() {
        if byte.is_ascii_alphanumeric() || b"/-._~".contains(&byte) {
            uri.push(char::from(byte));
        } else {
            uri.push_str(&format!("%{byte:02X}"));
        }
    }
    uri.parse().ok()
}

/// The path a document is checked as: a saved file's own (what it includes is read from beside it),
/// else its URI (it reads nothing).
fn scene_path(uri: &lsp::Uri) -> std::path::PathBuf {
    match uri.as_str().strip_prefix("file://").filter(|p| !p.contains('%')) {
        Some(path) => std::path::PathBuf::from(path),
        None => std::path::PathBuf::from(uri.as_str()),
    }
}

fn completion_kind(kind: NameKind) -> lsp::CompletionItemKind {
    match kind {
        NameKind::Drawing => lsp::CompletionItemKind::CLASS,
        NameKind::Skeleton => lsp::CompletionItemKind::STRUCT,
        NameKind::Control => lsp::CompletionItemKind::EVENT,
        NameKind::Sequence => lsp::CompletionItemKind::MODULE,
        NameKind::Cel => lsp::CompletionItemKind::VARIABLE,
        NameKind::Motion => lsp::CompletionItemKind::FUNCTION,
    }
}

#[allow(deprecated)] // `DocumentSymbol::deprecated` must be written although it is deprecated.
fn document_symbol(doc: &Doc, s: &ide::Symbol) -> lsp::DocumentSymbol {
    let kind = match s.kind {
        ide::SymbolKind::Film => lsp::SymbolKind::FILE,
        ide::SymbolKind::Camera => lsp::SymbolKind::OBJECT,
        ide::SymbolKind::Key => lsp::SymbolKind::EVENT,
        ide::SymbolKind::Name(NameKind::Drawing) => lsp::SymbolKind::CLASS,
        ide::SymbolKind::Name(NameKind::Skeleton) => lsp::SymbolKind::STRUCT,
        ide::SymbolKind::Name(NameKind::Control) => lsp::SymbolKind::FUNCTION,
        ide::SymbolKind::Name(NameKind::Sequence) => lsp::SymbolKind::MODULE,
        ide::SymbolKind::Name(NameKind::Cel) => lsp::SymbolKind::VARIABLE,
        ide::SymbolKind::Name(NameKind::Motion) => lsp::SymbolKind::EVENT,
    };
    lsp::DocumentSymbol {
        name: s.name.clone(),
        detail: (!s.detail.is_empty()).then(|| s.detail.clone()),
        kind,
        tags: None,
        deprecated: None,
        range: doc.range(s.span),
        selection_range: doc.range(s.name_span),
        children: (!s.children.is_empty()).then(|| s.children.iter().map(|c| document_symbol(doc, c)).collect()),
    }
}
