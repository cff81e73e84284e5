//! One analysed version of a document ([`Snapshot`]) and every question the server answers
//! from it: diagnostics, hover, definition, references, symbols, semantic tokens and code
//! actions. Pure functions of the snapshot: no I/O, no protocol loop, so the tests and the
//! bench call them directly.

use crate::text::LineIndex;
use lsp_types::{
    CodeAction, CodeActionKind, CodeActionOrCommand, Diagnostic as LspDiagnostic,
    DiagnosticRelatedInformation, DiagnosticSeverity, DocumentSymbol, Location, NumberOrString,
    Range, SemanticToken, SemanticTokenModifier, SemanticTokenType, SymbolKind, TextEdit, Uri,
    WorkspaceEdit,
};
use mindart_lang::check::Symbol;
use mindart_lang::diag::{Applicability, Diagnostic, Severity};
use mindart_lang::ir::{Module, ParamOrigin, Value};
use mindart_lang::pipeline::{compile_str, Compiled};
use mindart_lang::source::{FileId, Span};
use mindart_lang::syntax::ast;
use mindart_lang::syntax::parser::{CONTEXTUAL_KEYWORDS, KEYWORDS};
use mindart_lang::types::Type;
use std::collections::HashMap;
use std::str::FromStr;

/// The URI scheme of the embedded stdlib's read-only virtual documents
/// (`mindart-stdlib:///mindart.mbl`); their text is served by [`STDLIB_REQUEST`].
pub const STDLIB_SCHEME: &str = "mindart-stdlib";
/// The custom request that returns a virtual document's text: params `{ "uri": ... }`.
pub const STDLIB_REQUEST: &str = "mindart/stdlibDocument";

/// What a name denotes: a program-wide symbol, or a local of one behavior (state, behavior,
/// local index).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Target {
    Sym(Symbol),
    Local(usize, usize, usize),
}

#[derive(Clone, Copy, Debug)]
struct Occurrence {
    span: Span,
    target: Target,
    decl: bool,
}

/// A document's text as of `version`, checked, lowered and analysed, with a name index.
pub struct Snapshot {
    pub uri: Uri,
    pub version: i32,
    pub text: String,
    pub compiled: Compiled,
    /// Every name occurrence the checker resolved (declarations and uses), by position.
    index: Vec<Occurrence>,
    lines: HashMap<FileId, LineIndex>,
}

/// The path a `file:` URI names, percent-decoded; `None` for other schemes.
pub fn uri_path(uri: &Uri) -> Option<String> {
    let s = uri.as_str().strip_prefix("file://")?;
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            if let Some(b) = s
                .get(i + 1..i + 3)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
            {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8(out).ok()
}

/// A `file:` URI for a path (made absolute), percent-encoding what a URI cannot hold.
pub fn path_uri(path: &str) -> Option<Uri> {
    let abs = std::path::absolute(path).ok()?;
    let mut s = String::from("file://");
    for b in abs.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            s.push(b as char);
        } else {
            s.push_str(&format!("%{b:02X}"));
        }
    }
    Uri::from_str(&s).ok()
}

/// Check, lower and analyse `text` as the document `uri` (imports resolve beside its path).
pub fn analyze(uri: Uri, version: i32, text: String) -> Snapshot {
    let name = uri_path(&uri).unwrap_or_else(|| "untitled.mbl".to_string());
    let compiled = compile_str(&name, &text, &[]);
    let index = build_index(&compiled);
    let lines = compiled
        .sources
        .files()
        .map(|(id, f)| (id, LineIndex::new(&f.text)))
        .collect();
    Snapshot {
        uri,
        version,
        text,
        compiled,
        index,
        lines,
    }
}

fn program_states(p: &ast::Program) -> impl Iterator<Item = &ast::StateDecl> {
    p.members.iter().filter_map(|m| match m {
        ast::ProgramMember::State(s) => Some(s),
        _ => None,
    })
}

fn build_index(c: &Compiled) -> Vec<Occurrence> {
    let Some(ch) = &c.checked else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let mut decl = |span: Span, s: Symbol| {
        out.push(Occurrence {
            span,
            target: Target::Sym(s),
            decl: true,
        })
    };
    let mut n = [0usize; 5];
    for m in &ch.platform.members {
        let (k, id, mk): (usize, &ast::Ident, fn(usize) -> Symbol) = match m {
            ast::PlatformMember::Sensor(x) => (0, &x.name, Symbol::Sensor),
            ast::PlatformMember::Actuator(x) => (1, &x.name, Symbol::Actuator),
            ast::PlatformMember::Device(x) => (2, &x.name, Symbol::Device),
            ast::PlatformMember::Param(x) => (3, &x.name, Symbol::PlatformParam),
            ast::PlatformMember::Op(x) => (4, &x.name, Symbol::Op),
        };
        decl(id.span, mk(n[k]));
        n[k] += 1;
    }
    let mut behaviors: Vec<(Span, usize, usize)> = Vec::new();
    if let Some(p) = &ch.program {
        let (mut params, mut vars) = (0usize, 0usize);
        for m in &p.members {
            match m {
                ast::ProgramMember::Param(x) => {
                    decl(x.name.span, Symbol::ProgramParam(params));
                    params += 1;
                }
                ast::ProgramMember::Var(x) => {
                    decl(x.name.span, Symbol::Var(vars));
                    vars += 1;
                }
                ast::ProgramMember::Resource(_) | ast::ProgramMember::State(_) => {}
            }
        }
        for (si, s) in program_states(p).enumerate() {
            decl(s.name.span, Symbol::State(si));
            for (bi, b) in s.behaviors.iter().enumerate() {
                decl(b.name.span, Symbol::Behavior(si, bi));
                behaviors.push((b.span, si, bi));
            }
        }
    }
    for (&span, &sym) in &ch.names {
        let target = match sym {
            Symbol::Local(i) => {
                let Some(&(_, si, bi)) = behaviors.iter().find(|(b, ..)| {
                    b.file == span.file && b.start <= span.start && span.end <= b.end
                }) else {
                    continue;
                };
                Target::Local(si, bi, i)
            }
            s => Target::Sym(s),
        };
        let is_decl = match target {
            Target::Local(si, bi, i) => ch
                .behaviors
                .get(&(si, bi))
                .and_then(|b| b.locals.get(i))
                .is_some_and(|l| l.span == span),
            Target::Sym(_) => false,
        };
        out.push(Occurrence {
            span,
            target,
            decl: is_decl,
        });
    }
    out.sort_by_key(|o| (o.span.file, o.span.start, o.span.end));
    out
}

impl Snapshot {
    fn line_index(&self, f: FileId) -> Option<&LineIndex> {
        self.lines.get(&f)
    }

    /// The LSP range of a span in its own file.
    pub fn range(&self, span: Span) -> Range {
        let text = &self.compiled.sources.get(span.file).text;
        match self.line_index(span.file) {
            Some(idx) => idx.range(text, span.start as usize, span.end as usize),
            None => Range::default(),
        }
    }

    /// Byte offset of a position in the root document.
    pub fn offset(&self, pos: lsp_types::Position) -> usize {
        self.line_index(FileId(0))
            .map_or(0, |idx| idx.offset(&self.text, pos))
    }

    /// The URI a file of the compilation is opened under: the document itself, a stdlib
    /// virtual document, or an imported file on disk.
    pub fn file_uri(&self, f: FileId) -> Option<Uri> {
        if f == FileId(0) {
            return Some(self.uri.clone());
        }
        let name = &self.compiled.sources.get(f).name;
        match name.strip_prefix("<stdlib>/") {
            Some(rest) => Uri::from_str(&format!("{STDLIB_SCHEME}:///{rest}")).ok(),
            None => path_uri(name),
        }
    }

    fn location(&self, span: Span) -> Option<Location> {
        Some(Location::new(self.file_uri(span.file)?, self.range(span)))
    }

    // ---- diagnostics ----

    /// The diagnostics to publish: those in the document at their place; those in an
    /// imported file at the document's first character, naming the file.
    pub fn diagnostics(&self) -> Vec<LspDiagnostic> {
        self.compiled
            .diagnostics
            .iter()
            .map(|d| self.lsp_diagnostic(d))
            .collect()
    }

    fn lsp_diagnostic(&self, d: &Diagnostic) -> LspDiagnostic {
        let mut message = d.message.clone();
        let here = d.primary.span.file == FileId(0);
        if !here {
            let f = &self.compiled.sources.get(d.primary.span.file);
            let (l, c) = f.line_col(d.primary.span.start as usize);
            message = format!("{}:{l}:{c}: {message}", f.name);
        }
        for n in &d.notes {
            message.push_str(&format!("\nnote: {n}"));
        }
        if let Some(h) = &d.help {
            message.push_str(&format!("\nhelp: {h}"));
        }
        let related: Vec<DiagnosticRelatedInformation> = d
            .secondary
            .iter()
            .filter_map(|l| {
                Some(DiagnosticRelatedInformation {
                    location: self.location(l.span)?,
                    message: l.message.clone(),
                })
            })
            .collect();
        LspDiagnostic {
            range: if here {
                self.range(d.primary.span)
            } else {
                Range::default()
            },
            severity: Some(match d.severity {
                Severity::Error => DiagnosticSeverity::ERROR,
                Severity::Warning => DiagnosticSeverity::WARNING,
            }),
            code: Some(NumberOrString::String(d.code.to_string())),
            code_description: None,
            source: Some("mindartc".to_string()),
            message,
            related_information: (!related.is_empty()).then_some(related),
            tags: None,
            data: None,
        }
    }

    // ---- code actions ----

    /// A quick fix per suggestion of a diagnostic in the document whose range meets `range`;
    /// machine-applicable ones are preferred.
    pub fn code_actions(&self, range: Range) -> Vec<CodeActionOrCommand> {
        let mut out = Vec::new();
        for d in &self.compiled.diagnostics {
            if d.primary.span.file != FileId(0) || d.suggestions.is_empty() {
                continue;
            }
            let r = self.range(d.primary.span);
            if r.end < range.start || range.end < r.start {
                continue;
            }
            let many = d.suggestions.len() > 1;
            for s in d.suggestions.iter().filter(|s| s.span.file == FileId(0)) {
                let help = d
                    .help
                    .clone()
                    .unwrap_or_else(|| "apply the fix".to_string());
                let title = if many {
                    format!("{help} (`{}`)", s.replacement.trim())
                } else {
                    help
                };
                let edit = TextEdit::new(self.range(s.span), s.replacement.clone());
                out.push(CodeActionOrCommand::CodeAction(CodeAction {
                    title: format!("{}: {title}", d.code),
                    kind: Some(CodeActionKind::QUICKFIX),
                    diagnostics: Some(vec![self.lsp_diagnostic(d)]),
                    edit: Some(WorkspaceEdit {
                        changes: Some(HashMap::from([(self.uri.clone(), vec![edit])])),
                        ..WorkspaceEdit::default()
                    }),
                    command: None,
                    is_preferred: Some(s.applicability == Applicability::MachineApplicable),
                    disabled: None,
                    data: None,
                }));
            }
        }
        out
    }

    // ---- names ----

    /// The occurrence under `offset` in the document (the innermost when several touch it).
    fn at(&self, offset: usize) -> Option<&Occurrence> {
        self.index
            .iter()
            .filter(|o| {
                o.span.file == FileId(0)
                    && o.span.start as usize <= offset
                    && offset <= o.span.end as usize
            })
            .min_by_key(|o| o.span.len())
    }

    fn decl_span(&self, t: Target) -> Option<Span> {
        if let Target::Local(si, bi, i) = t {
            let ch = self.compiled.checked.as_ref()?;
            return ch.behaviors.get(&(si, bi))?.locals.get(i).map(|l| l.span);
        }
        self.index
            .iter()
            .find(|o| o.decl && o.target == t)
            .map(|o| o.span)
    }

    pub fn definition(&self, offset: usize) -> Option<Location> {
        let o = self.at(offset)?;
        self.location(self.decl_span(o.target)?)
    }

    pub fn references(&self, offset: usize, include_decl: bool) -> Vec<Location> {
        let Some(o) = self.at(offset) else {
            return Vec::new();
        };
        let t = o.target;
        let decl = self.decl_span(t);
        let mut spans: Vec<Span> = self
            .index
            .iter()
            .filter(|x| x.target == t && !x.decl && Some(x.span) != decl)
            .map(|x| x.span)
            .collect();
        if include_decl {
            spans.extend(decl);
        }
        spans.sort_by_key(|s| (s.file, s.start));
        spans.dedup();
        spans.into_iter().filter_map(|s| self.location(s)).collect()
    }

    // ---- hover ----

    /// Markdown for the name under `offset`.
    pub fn hover(&self, offset: usize) -> Option<(String, Range)> {
        let o = *self.at(offset)?;
        let text = self.describe(o.target)?;
        Some((text, self.range(o.span)))
    }

    fn describe(&self, t: Target) -> Option<String> {
        let ch = self.compiled.checked.as_ref()?;
        let m = self.compiled.module.as_ref();
        let block = |s: String| format!("```mbl\n{s}\n```");
        Some(match t {
            Target::Local(si, bi, i) => {
                let l = ch.behaviors.get(&(si, bi))?.locals.get(i)?;
                format!(
                    "{}\n\nlocal{}",
                    block(format!("let {}: {}", l.name, l.ty)),
                    unit_note(&l.ty)
                )
            }
            Target::Sym(s) => {
                let m = m?;
                match s {
                    Symbol::Sensor(i) => {
                        let x = m.platform.sensors.get(i)?;
                        format!(
                            "{}\n\nsensor of platform `{}`{}",
                            block(format!("sensor {}: {}", x.name, x.ty)),
                            m.platform.name,
                            unit_note(&x.ty)
                        )
                    }
                    Symbol::Actuator(i) => {
                        let x = m.platform.actuators.get(i)?;
                        format!(
                            "{}\n\nactuator of platform `{}`: command it with `{}(...) for DURATION`",
                            block(format!("actuator {}({})", x.name, formals(&x.params))),
                            m.platform.name,
                            x.name
                        )
                    }
                    Symbol::Device(i) => {
                        let x = m.platform.devices.get(i)?;
                        let proto = m
                            .resources
                            .iter()
                            .find(|r| r.device == i)
                            .map_or("none", |r| r.protocol.as_str());
                        let restore = if x.restore_ms > 0 {
                            format!(" restore {}", ms(u64::from(x.restore_ms)))
                        } else {
                            String::new()
                        };
                        format!(
                            "{}\n\ndevice of platform `{}`; resource protocol `{proto}`",
                            block(format!(
                                "device {}{}{restore}",
                                x.name,
                                if x.stateful { " stateful" } else { "" }
                            )),
                            m.platform.name
                        )
                    }
                    Symbol::PlatformParam(i) => self.param(m, i)?,
                    Symbol::ProgramParam(i) => {
                        let np = m
                            .params
                            .iter()
                            .filter(|p| p.origin == ParamOrigin::Platform)
                            .count();
                        self.param(m, np + i)?
                    }
                    Symbol::Op(i) => {
                        let x = m.platform.ops.get(i)?;
                        let ret = x.ret.as_ref().map_or(String::new(), |t| format!(" -> {t}"));
                        let devs: Vec<&str> = x
                            .devices
                            .iter()
                            .filter_map(|&d| m.platform.devices.get(d).map(|d| d.name.as_str()))
                            .collect();
                        let acts: Vec<&str> = x
                            .actuators
                            .iter()
                            .filter_map(|&a| m.platform.actuators.get(a).map(|a| a.name.as_str()))
                            .collect();
                        format!(
                            "{}\n\n- takes: {}\n- devices: {}\n- actuators: {}\n- {}",
                            block(format!("op {}({}){ret}", x.name, formals(&x.params))),
                            if x.takes_ms == 0 {
                                "instantaneous".to_string()
                            } else {
                                ms(u64::from(x.takes_ms))
                            },
                            list(&devs),
                            list(&acts),
                            if x.atomic {
                                "atomic: runs to its end without preemption"
                            } else {
                                "not atomic: the behavior can be preempted while it runs"
                            }
                        )
                    }
                    Symbol::Var(i) => {
                        let x = m.vars.get(i)?;
                        format!(
                            "{}\n\nprogram var{}",
                            block(format!(
                                "var {}: {} = {}",
                                x.name,
                                x.ty,
                                value(&x.ty, x.init)
                            )),
                            unit_note(&x.ty)
                        )
                    }
                    Symbol::State(i) => {
                        let x = m.states.get(i)?;
                        let mut bs: Vec<String> = x
                            .behaviors
                            .iter()
                            .map(|b| format!("`{}` ({})", b.name, b.priority))
                            .collect();
                        if bs.is_empty() {
                            bs.push("none".into());
                        }
                        format!(
                            "{}\n\nbehaviors: {}",
                            block(format!(
                                "{}state {}",
                                if x.initial { "initial " } else { "" },
                                x.name
                            )),
                            bs.join(", ")
                        )
                    }
                    Symbol::Behavior(si, bi) => self.behavior(m, si, bi)?,
                    Symbol::Builtin(b) => block(format!("builtin {}", b.name())),
                    Symbol::StackMethod(s) => block(format!("stack method {s:?}").to_lowercase()),
                    Symbol::Local(_) => return None,
                }
            }
        })
    }

    fn param(&self, m: &Module, i: usize) -> Option<String> {
        let p = m.params.get(i)?;
        let origin = match p.origin {
            ParamOrigin::Platform => format!("platform `{}`", m.platform.name),
            ParamOrigin::Program => format!("program `{}`", m.name),
        };
        Some(format!(
            "```mbl\nparam {}: {}\n```\n\nvalue `{}`: the default declared in {origin} (override with `--set {}=VALUE`){}",
            p.name,
            p.ty,
            value(&p.ty, p.value),
            p.name,
            unit_note(&p.ty)
        ))
    }

    fn behavior(&self, m: &Module, si: usize, bi: usize) -> Option<String> {
        let b = m.states.get(si)?.behaviors.get(bi)?;
        let f = self.compiled.analysis.as_ref()?.behavior(si, bi)?;
        let mut s = format!(
            "```mbl\nbehavior {} priority {}\n```\n\n- priority: base {}, effective {}\n- blocking: B = {}",
            b.name, b.priority, f.base_priority, f.effective_priority, f.blocking
        );
        if let Some(eq) = mindart_lang::analysis::report::blocking_equation(
            m,
            si,
            &b.name,
            f.blocking,
            &f.blocking_chain,
        ) {
            if !f.blocking_chain.is_empty() {
                s.push_str(&format!(": `{eq}`"));
            }
        }
        match (f.deadline_ms, f.slack_ms) {
            (Some(d), Some(sl)) => s.push_str(&format!(
                "\n- deadline: {} (start blocking {}), slack {}ms{}",
                ms(u64::from(d)),
                f.start_blocking,
                sl,
                if sl < 0 { " (missed: E0302)" } else { "" }
            )),
            (Some(d), None) => s.push_str(&format!(
                "\n- deadline: {} (start blocking {}), slack unbounded",
                ms(u64::from(d)),
                f.start_blocking
            )),
            (None, _) => s.push_str("\n- deadline: none"),
        }
        let names = |ds: &[usize]| -> String {
            let v: Vec<&str> = ds
                .iter()
                .filter_map(|&d| m.platform.devices.get(d).map(|d| d.name.as_str()))
                .collect();
            list(&v)
        };
        s.push_str(&format!(
            "\n- locks: {}\n- uses: {}",
            names(&f.locks),
            names(&f.uses)
        ));
        Some(s)
    }

    // ---- outline ----

    /// States with their behaviors, and the program's params, vars and resources; platforms
    /// declared in the document with their members.
    #[allow(deprecated)] // `DocumentSymbol::deprecated` must still be written
    pub fn document_symbols(&self) -> Vec<DocumentSymbol> {
        let sym = |name: &str,
                   detail: Option<String>,
                   kind,
                   span: Span,
                   sel: Span,
                   children: Vec<DocumentSymbol>| DocumentSymbol {
            name: name.to_string(),
            detail,
            kind,
            tags: None,
            deprecated: None,
            range: self.range(span),
            selection_range: self.range(sel),
            children: (!children.is_empty()).then_some(children),
        };
        let mut out = Vec::new();
        let Some(root) = self.compiled.files.first() else {
            return out;
        };
        for item in &root.items {
            match item {
                ast::Item::Import(_) => {}
                ast::Item::Platform(p) => {
                    let kids = p
                        .members
                        .iter()
                        .map(|m| {
                            let (id, kind, span, what) = match m {
                                ast::PlatformMember::Sensor(x) => {
                                    (&x.name, SymbolKind::FIELD, x.span, "sensor")
                                }
                                ast::PlatformMember::Actuator(x) => {
                                    (&x.name, SymbolKind::METHOD, x.span, "actuator")
                                }
                                ast::PlatformMember::Device(x) => {
                                    (&x.name, SymbolKind::OBJECT, x.span, "device")
                                }
                                ast::PlatformMember::Param(x) => {
                                    (&x.name, SymbolKind::CONSTANT, x.span, "param")
                                }
                                ast::PlatformMember::Op(x) => {
                                    (&x.name, SymbolKind::FUNCTION, x.span, "op")
                                }
                            };
                            sym(&id.name, Some(what.into()), kind, span, id.span, Vec::new())
                        })
                        .collect();
                    out.push(sym(
                        &p.name.name,
                        Some("platform".into()),
                        SymbolKind::INTERFACE,
                        p.span,
                        p.name.span,
                        kids,
                    ));
                }
                ast::Item::Program(p) => {
                    let kids = p
                        .members
                        .iter()
                        .map(|m| match m {
                            ast::ProgramMember::Param(x) => sym(
                                &x.name.name,
                                Some("param".into()),
                                SymbolKind::CONSTANT,
                                x.span,
                                x.name.span,
                                Vec::new(),
                            ),
                            ast::ProgramMember::Var(x) => sym(
                                &x.name.name,
                                Some("var".into()),
                                SymbolKind::VARIABLE,
                                x.span,
                                x.name.span,
                                Vec::new(),
                            ),
                            ast::ProgramMember::Resource(x) => sym(
                                &x.device.name,
                                Some(format!("resource: {}", x.protocol.as_str())),
                                SymbolKind::OBJECT,
                                x.span,
                                x.device.span,
                                Vec::new(),
                            ),
                            ast::ProgramMember::State(s) => {
                                let bs = s
                                    .behaviors
                                    .iter()
                                    .map(|b| {
                                        sym(
                                            &b.name.name,
                                            Some(format!("priority {}", b.priority)),
                                            SymbolKind::EVENT,
                                            b.span,
                                            b.name.span,
                                            Vec::new(),
                                        )
                                    })
                                    .collect();
                                sym(
                                    &s.name.name,
                                    Some(if s.initial { "initial state" } else { "state" }.into()),
                                    SymbolKind::CLASS,
                                    s.span,
                                    s.name.span,
                                    bs,
                                )
                            }
                        })
                        .collect();
                    out.push(sym(
                        &p.name.name,
                        Some(format!("program on {}", p.platform.name)),
                        SymbolKind::MODULE,
                        p.span,
                        p.name.span,
                        kids,
                    ));
                }
            }
        }
        out
    }

    // ---- semantic tokens ----

    /// The document's tokens, delta-encoded against [`TOKEN_TYPES`] and [`TOKEN_MODIFIERS`].
    pub fn semantic_tokens(&self) -> Vec<SemanticToken> {
        use mindart_lang::syntax::lexer::{lex, TokKind};
        let lexed = lex(&self.text, FileId(0));
        let resolved: HashMap<(u32, u32), &Occurrence> = self
            .index
            .iter()
            .filter(|o| o.span.file == FileId(0))
            .map(|o| ((o.span.start, o.span.end), o))
            .collect();
        // (start, end, type, modifiers)
        let mut raw: Vec<(usize, usize, u32, u32)> = Vec::new();
        for t in &lexed.toks {
            let word = self.text.get(t.start..t.end).unwrap_or("");
            let kind = match t.kind {
                TokKind::Word if is_keyword(word) => Some((TT_KEYWORD, 0)),
                TokKind::Word => match resolved.get(&(t.start as u32, t.end as u32)) {
                    Some(o) => Some(token_of(o)),
                    None => Some((TT_VARIABLE, 0)),
                },
                TokKind::Number => Some((TT_NUMBER, 0)),
                TokKind::Str => Some((TT_STRING, 0)),
                TokKind::Color => Some((TT_ENUM_MEMBER, MOD_READONLY)),
                TokKind::Punct => Some((TT_OPERATOR, 0)),
                TokKind::Open(_) | TokKind::Close(_) => None,
            };
            if let Some((ty, m)) = kind {
                raw.push((t.start, t.end, ty, m));
            }
        }
        for c in &lexed.comments {
            raw.push((c.span.start as usize, c.span.end as usize, TT_COMMENT, 0));
        }
        raw.sort_by_key(|r| r.0);
        let Some(idx) = self.line_index(FileId(0)) else {
            return Vec::new();
        };
        let mut out = Vec::with_capacity(raw.len());
        let (mut pl, mut pc) = (0u32, 0u32);
        for (start, end, ty, m) in raw {
            // A token may not span lines: a block comment is one token per line.
            let mut a = start;
            while a < end {
                let line_end = self.text[a..end].find('\n').map_or(end, |i| a + i);
                let p = idx.position(&self.text, a);
                let q = idx.position(&self.text, line_end);
                if q.character > p.character {
                    let dl = p.line - pl;
                    let dc = if dl == 0 {
                        p.character - pc
                    } else {
                        p.character
                    };
                    out.push(SemanticToken {
                        delta_line: dl,
                        delta_start: dc,
                        length: q.character - p.character,
                        token_type: ty,
                        token_modifiers_bitset: m,
                    });
                    pl = p.line;
                    pc = p.character;
                }
                a = line_end + 1;
            }
        }
        out
    }
}

/// Whether `word` is highlighted as a keyword: the parser's reserved words and the words it
/// treats as keywords only in context (together every `kw_*` rule of `mbl.pest`; a test keeps
/// them equal).
fn is_keyword(word: &str) -> bool {
    KEYWORDS.contains(&word) || CONTEXTUAL_KEYWORDS.contains(&word)
}

/// The semantic token legend, indexed by the `TT_*` constants.
pub const TOKEN_TYPES: &[SemanticTokenType] = &[
    SemanticTokenType::KEYWORD,
    SemanticTokenType::VARIABLE,
    SemanticTokenType::PARAMETER,
    SemanticTokenType::FUNCTION,
    SemanticTokenType::METHOD,
    SemanticTokenType::ENUM_MEMBER,
    SemanticTokenType::TYPE,
    SemanticTokenType::PROPERTY,
    SemanticTokenType::NUMBER,
    SemanticTokenType::STRING,
    SemanticTokenType::COMMENT,
    SemanticTokenType::OPERATOR,
    SemanticTokenType::CLASS,
    SemanticTokenType::EVENT,
];
const TT_KEYWORD: u32 = 0;
const TT_VARIABLE: u32 = 1;
const TT_PARAMETER: u32 = 2;
const TT_FUNCTION: u32 = 3;
const TT_METHOD: u32 = 4;
const TT_ENUM_MEMBER: u32 = 5;
const TT_TYPE: u32 = 6;
const TT_PROPERTY: u32 = 7;
const TT_NUMBER: u32 = 8;
const TT_STRING: u32 = 9;
const TT_COMMENT: u32 = 10;
const TT_OPERATOR: u32 = 11;
const TT_CLASS: u32 = 12;
const TT_EVENT: u32 = 13;

/// The modifier legend: bit i is `TOKEN_MODIFIERS[i]`.
pub const TOKEN_MODIFIERS: &[SemanticTokenModifier] = &[
    SemanticTokenModifier::DECLARATION,
    SemanticTokenModifier::READONLY,
    SemanticTokenModifier::DEFAULT_LIBRARY,
];
const MOD_DECLARATION: u32 = 1;
const MOD_READONLY: u32 = 2;
const MOD_DEFAULT_LIBRARY: u32 = 4;

fn token_of(o: &Occurrence) -> (u32, u32) {
    let decl = if o.decl { MOD_DECLARATION } else { 0 };
    let (ty, m) = match o.target {
        Target::Local(..) => (TT_VARIABLE, 0),
        Target::Sym(s) => match s {
            Symbol::Sensor(_) => (TT_PROPERTY, MOD_READONLY),
            Symbol::Actuator(_) => (TT_METHOD, 0),
            Symbol::Device(_) => (TT_TYPE, 0),
            Symbol::PlatformParam(_) | Symbol::ProgramParam(_) => (TT_PARAMETER, MOD_READONLY),
            Symbol::Op(_) => (TT_FUNCTION, 0),
            Symbol::Var(_) | Symbol::Local(_) => (TT_VARIABLE, 0),
            Symbol::State(_) => (TT_CLASS, 0),
            Symbol::Behavior(..) => (TT_EVENT, 0),
            Symbol::Builtin(_) => (TT_FUNCTION, MOD_DEFAULT_LIBRARY),
            Symbol::StackMethod(_) => (TT_METHOD, MOD_DEFAULT_LIBRARY),
        },
    };
    (ty, m | decl)
}

fn formals(ps: &[(String, Type)]) -> String {
    ps.iter()
        .map(|(n, t)| format!("{n}: {t}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn list(xs: &[&str]) -> String {
    if xs.is_empty() {
        "none".to_string()
    } else {
        xs.iter()
            .map(|x| format!("`{x}`"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

fn ms(v: u64) -> String {
    mindart_lang::ir::Bound::Ms(v).to_string()
}

/// What unit a quantity is written and stored in.
fn unit_note(t: &Type) -> &'static str {
    match t {
        Type::Length => "; a length, stored in m (literals `0.5m`, `20cm`)",
        Type::Duration => "; a duration, stored in s (literals `2s`, `100ms`)",
        Type::Angle => "; an angle, stored in rad (literals `90deg`, `1.2rad`)",
        _ => "",
    }
}

/// A value as MBL would write it for its type.
fn value(t: &Type, v: Value) -> String {
    let num = |x: f32| {
        let s = format!("{x}");
        if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
            s
        } else {
            format!("{s}.0")
        }
    };
    match (t, v) {
        (_, Value::Bool(b)) => b.to_string(),
        (_, Value::Int(i)) => i.to_string(),
        (Type::Duration, Value::Num(x)) => ms(u64::from(mindart_lang::ir::secs_to_ms(x))),
        (Type::Length, Value::Num(x)) => format!("{}m", num(x).trim_end_matches(".0")),
        (Type::Angle, Value::Num(x)) => {
            format!("{}deg", num(x.to_degrees()).trim_end_matches(".0"))
        }
        (_, Value::Num(x)) => num(x),
        (_, Value::Pos(x, y)) => format!("({}, {})", num(x), num(y)),
        (_, Value::Pose(x, y, th)) => format!("({}, {}, {})", num(x), num(y), num(th)),
        (_, Value::Color(c)) => mindart_lang::types::COLORS
            .get(usize::from(c))
            .map_or(format!("#{c}"), |n| format!("#{n}")),
        (_, Value::None) => "none".to_string(),
        (_, Value::Unit) => "(empty)".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keywords_are_the_grammars() {
        let pest = include_str!("../../lang/src/syntax/mbl.pest");
        let mut from_pest: Vec<&str> = pest
            .lines()
            .filter_map(|l| l.trim().strip_prefix("kw_"))
            .filter_map(|l| l.split('"').nth(1))
            .collect();
        from_pest.sort_unstable();
        from_pest.dedup();
        let mut ours = [KEYWORDS, CONTEXTUAL_KEYWORDS].concat();
        ours.sort_unstable();
        assert_eq!(ours, from_pest);
    }

    #[test]
    fn file_uris_round_trip() {
        let u = path_uri("/tmp/a b/c.mbl");
        let u = u.unwrap_or_else(|| Uri::from_str("file:///").unwrap_or_else(|e| panic!("{e}")));
        assert_eq!(u.as_str(), "file:///tmp/a%20b/c.mbl");
        assert_eq!(uri_path(&u).as_deref(), Some("/tmp/a b/c.mbl"));
    }
}
