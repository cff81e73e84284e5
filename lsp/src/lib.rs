//! The MBL language server (`mindartc lsp`): the protocol loop over `lsp-server`, the open
//! documents, and the analysis worker. What each request answers lives in [`analysis`];
//! offsets and positions in [`text`].
//!
//! Analysis runs on one worker thread: an open or a change only sends the new text there, and
//! requests are answered at once from the latest finished [`analysis::Snapshot`], so typing
//! never waits on a check. The worker keeps only the newest text of each document it has not
//! started yet, so a burst of keystrokes costs one check.

pub mod analysis;
pub mod text;

use analysis::{Snapshot, STDLIB_REQUEST, STDLIB_SCHEME};
use crossbeam_channel::{select, Receiver, Sender};
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, RequestId, Response};
use lsp_types::notification::{
    DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, Notification as _,
    PublishDiagnostics,
};
use lsp_types::request::{
    CodeActionRequest, DocumentSymbolRequest, Formatting, GotoDefinition, HoverRequest, References,
    Request as _, SemanticTokensFullRequest,
};
use lsp_types::{
    CodeActionProviderCapability, DocumentSymbolResponse, GotoDefinitionResponse, Hover,
    HoverContents, HoverProviderCapability, MarkupContent, MarkupKind, OneOf, Position,
    PublishDiagnosticsParams, Range, SemanticTokens, SemanticTokensFullOptions,
    SemanticTokensLegend, SemanticTokensOptions, SemanticTokensResult,
    SemanticTokensServerCapabilities, ServerCapabilities, TextDocumentSyncCapability,
    TextDocumentSyncKind, TextEdit, Uri,
};
use std::collections::HashMap;
use std::sync::Arc;

type Error = Box<dyn std::error::Error + Send + Sync>;

/// What the server offers (sent in the `initialize` response).
pub fn capabilities() -> ServerCapabilities {
    ServerCapabilities {
        text_document_sync: Some(TextDocumentSyncCapability::Kind(
            TextDocumentSyncKind::INCREMENTAL,
        )),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        references_provider: Some(OneOf::Left(true)),
        document_symbol_provider: Some(OneOf::Left(true)),
        document_formatting_provider: Some(OneOf::Left(true)),
        code_action_provider: Some(CodeActionProviderCapability::Simple(true)),
        semantic_tokens_provider: Some(SemanticTokensServerCapabilities::SemanticTokensOptions(
            SemanticTokensOptions {
                legend: SemanticTokensLegend {
                    token_types: analysis::TOKEN_TYPES.to_vec(),
                    token_modifiers: analysis::TOKEN_MODIFIERS.to_vec(),
                },
                full: Some(SemanticTokensFullOptions::Bool(true)),
                range: None,
                work_done_progress_options: Default::default(),
            },
        )),
        ..ServerCapabilities::default()
    }
}

/// Serve on stdin/stdout until the client says `exit`.
pub fn run_stdio() -> Result<(), Error> {
    let (connection, io) = Connection::stdio();
    run(&connection)?;
    drop(connection);
    io.join()?;
    Ok(())
}

/// Serve one client on `connection`: the handshake, then the loop until `shutdown`.
pub fn run(connection: &Connection) -> Result<(), Error> {
    let caps = serde_json::to_value(capabilities())?;
    connection.initialize(caps)?;
    let (jobs_tx, jobs_rx) = crossbeam_channel::unbounded::<Job>();
    let (done_tx, done_rx) = crossbeam_channel::unbounded::<Arc<Snapshot>>();
    let worker = std::thread::Builder::new()
        .name("mbl-analysis".into())
        .spawn(move || worker(jobs_rx, done_tx))?;
    let mut server = Server {
        docs: HashMap::new(),
        snapshots: HashMap::new(),
        jobs: jobs_tx,
    };
    let result = server.main_loop(connection, &done_rx);
    drop(server);
    // The worker ends when its job channel closes.
    let _ = worker.join();
    result
}

struct Job {
    uri: Uri,
    version: i32,
    text: String,
}

/// The analysis thread: newest job per document first, older texts of it dropped.
fn worker(jobs: Receiver<Job>, done: Sender<Arc<Snapshot>>) {
    while let Ok(first) = jobs.recv() {
        let mut pending: Vec<Job> = vec![first];
        while let Ok(j) = jobs.try_recv() {
            match pending.iter_mut().find(|p| p.uri == j.uri) {
                Some(p) => *p = j,
                None => pending.push(j),
            }
        }
        for j in pending {
            // The compiler does not panic on any input (docs/spec.md, CLI-1); should it ever,
            // this document goes unanalysed for this version instead of the server dying.
            let analysed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                analysis::analyze(j.uri, j.version, j.text)
            }));
            if let Ok(snap) = analysed {
                if done.send(Arc::new(snap)).is_err() {
                    return;
                }
            }
        }
    }
}

struct Doc {
    version: i32,
    text: String,
}

struct Server {
    docs: HashMap<Uri, Doc>,
    snapshots: HashMap<Uri, Arc<Snapshot>>,
    jobs: Sender<Job>,
}

impl Server {
    fn main_loop(&mut self, c: &Connection, done: &Receiver<Arc<Snapshot>>) -> Result<(), Error> {
        loop {
            select! {
                recv(c.receiver) -> msg => {
                    let Ok(msg) = msg else { return Ok(()) };
                    match msg {
                        Message::Request(req) => {
                            if c.handle_shutdown(&req)? {
                                return Ok(());
                            }
                            let resp = self.request(req);
                            c.sender.send(Message::Response(resp))?;
                        }
                        Message::Notification(n) => self.notification(n),
                        Message::Response(_) => {}
                    }
                }
                recv(done) -> snap => {
                    let Ok(snap) = snap else { return Ok(()) };
                    self.finished(c, snap)?;
                }
            }
        }
    }

    /// A finished analysis: keep it if it is not older than the one kept, and publish its
    /// diagnostics for its version.
    fn finished(&mut self, c: &Connection, snap: Arc<Snapshot>) -> Result<(), Error> {
        let Some(doc) = self.docs.get(&snap.uri) else {
            return Ok(()); // closed meanwhile
        };
        if snap.version > doc.version {
            return Ok(());
        }
        if let Some(old) = self.snapshots.get(&snap.uri) {
            if old.version > snap.version {
                return Ok(());
            }
        }
        let params = PublishDiagnosticsParams {
            uri: snap.uri.clone(),
            diagnostics: snap.diagnostics(),
            version: Some(snap.version),
        };
        self.snapshots.insert(snap.uri.clone(), snap);
        c.sender.send(Message::Notification(Notification::new(
            PublishDiagnostics::METHOD.to_string(),
            params,
        )))?;
        Ok(())
    }

    fn schedule(&self, uri: &Uri) {
        if let Some(d) = self.docs.get(uri) {
            let _ = self.jobs.send(Job {
                uri: uri.clone(),
                version: d.version,
                text: d.text.clone(),
            });
        }
    }

    fn notification(&mut self, n: Notification) {
        match n.method.as_str() {
            DidOpenTextDocument::METHOD => {
                if let Ok(p) =
                    n.extract::<lsp_types::DidOpenTextDocumentParams>(DidOpenTextDocument::METHOD)
                {
                    let uri = p.text_document.uri;
                    self.docs.insert(
                        uri.clone(),
                        Doc {
                            version: p.text_document.version,
                            text: p.text_document.text,
                        },
                    );
                    self.schedule(&uri);
                }
            }
            DidChangeTextDocument::METHOD => {
                if let Ok(p) = n.extract::<lsp_types::DidChangeTextDocumentParams>(
                    DidChangeTextDocument::METHOD,
                ) {
                    let uri = p.text_document.uri;
                    if let Some(d) = self.docs.get_mut(&uri) {
                        text::apply_changes(&mut d.text, p.content_changes);
                        d.version = p.text_document.version;
                        self.schedule(&uri);
                    }
                }
            }
            DidCloseTextDocument::METHOD => {
                if let Ok(p) =
                    n.extract::<lsp_types::DidCloseTextDocumentParams>(DidCloseTextDocument::METHOD)
                {
                    self.docs.remove(&p.text_document.uri);
                    self.snapshots.remove(&p.text_document.uri);
                }
            }
            _ => {}
        }
    }

    fn request(&self, req: Request) -> Response {
        let id = req.id.clone();
        match self.answer(req) {
            Ok(v) => Response::new_ok(id, v),
            Err((code, msg)) => Response::new_err(id, code as i32, msg),
        }
    }

    /// The latest finished analysis of a document (possibly of an older version).
    fn snapshot(&self, uri: &Uri) -> Option<&Arc<Snapshot>> {
        self.snapshots.get(uri)
    }

    fn answer(&self, req: Request) -> Result<serde_json::Value, (ErrorCode, String)> {
        fn params<P: serde::de::DeserializeOwned>(
            req: Request,
            method: &str,
        ) -> Result<(RequestId, P), (ErrorCode, String)> {
            req.extract(method)
                .map_err(|e| (ErrorCode::InvalidParams, format!("{e:?}")))
        }
        fn json<T: serde::Serialize>(v: T) -> Result<serde_json::Value, (ErrorCode, String)> {
            serde_json::to_value(v).map_err(|e| (ErrorCode::InternalError, e.to_string()))
        }
        let null = serde_json::Value::Null;
        match req.method.as_str() {
            HoverRequest::METHOD => {
                let (_, p): (_, lsp_types::HoverParams) = params(req, HoverRequest::METHOD)?;
                let pp = p.text_document_position_params;
                let Some(s) = self.snapshot(&pp.text_document.uri) else {
                    return Ok(null);
                };
                match s.hover(s.offset(pp.position)) {
                    Some((value, range)) => json(Hover {
                        contents: HoverContents::Markup(MarkupContent {
                            kind: MarkupKind::Markdown,
                            value,
                        }),
                        range: Some(range),
                    }),
                    None => Ok(null),
                }
            }
            GotoDefinition::METHOD => {
                let (_, p): (_, lsp_types::GotoDefinitionParams) =
                    params(req, GotoDefinition::METHOD)?;
                let pp = p.text_document_position_params;
                let Some(s) = self.snapshot(&pp.text_document.uri) else {
                    return Ok(null);
                };
                match s.definition(s.offset(pp.position)) {
                    Some(l) => json(GotoDefinitionResponse::Scalar(l)),
                    None => Ok(null),
                }
            }
            References::METHOD => {
                let (_, p): (_, lsp_types::ReferenceParams) = params(req, References::METHOD)?;
                let pp = p.text_document_position;
                let Some(s) = self.snapshot(&pp.text_document.uri) else {
                    return Ok(null);
                };
                json(s.references(s.offset(pp.position), p.context.include_declaration))
            }
            DocumentSymbolRequest::METHOD => {
                let (_, p): (_, lsp_types::DocumentSymbolParams) =
                    params(req, DocumentSymbolRequest::METHOD)?;
                let Some(s) = self.snapshot(&p.text_document.uri) else {
                    return Ok(null);
                };
                json(DocumentSymbolResponse::Nested(s.document_symbols()))
            }
            SemanticTokensFullRequest::METHOD => {
                let (_, p): (_, lsp_types::SemanticTokensParams) =
                    params(req, SemanticTokensFullRequest::METHOD)?;
                let Some(s) = self.snapshot(&p.text_document.uri) else {
                    return Ok(null);
                };
                json(SemanticTokensResult::Tokens(SemanticTokens {
                    result_id: None,
                    data: s.semantic_tokens(),
                }))
            }
            CodeActionRequest::METHOD => {
                let (_, p): (_, lsp_types::CodeActionParams) =
                    params(req, CodeActionRequest::METHOD)?;
                let uri = &p.text_document.uri;
                let (Some(s), Some(d)) = (self.snapshot(uri), self.docs.get(uri)) else {
                    return Ok(null);
                };
                // Edits computed on an older text would land in the wrong place.
                if s.version != d.version {
                    return json(Vec::<lsp_types::CodeActionOrCommand>::new());
                }
                json(s.code_actions(p.range))
            }
            Formatting::METHOD => {
                let (_, p): (_, lsp_types::DocumentFormattingParams) =
                    params(req, Formatting::METHOD)?;
                let Some(d) = self.docs.get(&p.text_document.uri) else {
                    return Ok(null);
                };
                match mindart_lang::syntax::format_source(&d.text) {
                    Ok(f) if f == d.text => json(Vec::<TextEdit>::new()),
                    Ok(f) => {
                        let idx = text::LineIndex::new(&d.text);
                        let end = idx.position(&d.text, d.text.len());
                        json(vec![TextEdit::new(Range::new(Position::new(0, 0), end), f)])
                    }
                    // Syntax errors: nothing to format (the diagnostics say why).
                    Err(_) => Ok(null),
                }
            }
            STDLIB_REQUEST => {
                let (_, p): (_, serde_json::Value) = params(req, STDLIB_REQUEST)?;
                let uri = p.get("uri").and_then(|u| u.as_str()).unwrap_or("");
                let name = uri
                    .strip_prefix(STDLIB_SCHEME)
                    .and_then(|r| r.strip_prefix(":///"))
                    .and_then(|r| r.strip_suffix(".mbl"))
                    .unwrap_or("");
                match mindart_lang::stdlib::lookup(name) {
                    Some((_, text)) => json(text),
                    None => Err((
                        ErrorCode::InvalidParams,
                        format!("no stdlib document `{uri}`"),
                    )),
                }
            }
            m => Err((ErrorCode::MethodNotFound, format!("unhandled method {m}"))),
        }
    }
}
