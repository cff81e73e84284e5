//! The canonical layout of MBL source (`mindartc fmt`): 4-space indent, one member or
//! statement per line, `{` on the header line, one blank line between items, states and
//! behaviors, at most one kept blank line elsewhere, every comment kept in order.
//!
//! It prints the AST as it is (parentheses only where the AST has `Paren`) and must not know
//! names or types; it relies on the parser for what is valid.

use crate::diag::Diagnostic;
use crate::source::{FileId, Span};
use crate::syntax::ast::*;
use std::cell::RefCell;

thread_local! {
    /// The text [`format_source`] is formatting, so number literals are printed as the user
    /// spelled them: `2.0s` stays `2.0s`, and `9007199254740993ms` is not rounded through an
    /// `f64` (docs/spec.md, "Formatter").
    static SOURCE: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// The source text of a number literal at `span` while [`format_source`] runs, if it is one:
/// digits first, then digits, `.`, `_`, and the unit letters.
fn spelled(span: Span, unit: &str) -> Option<String> {
    SOURCE.with(|s| {
        let s = s.borrow();
        let t = s.as_deref()?.get(span.start as usize..span.end as usize)?;
        let num = t.strip_suffix(unit)?;
        let ok = num.starts_with(|c: char| c.is_ascii_digit())
            && num
                .chars()
                .all(|c| c.is_ascii_digit() || c == '.' || c == '_');
        ok.then(|| t.to_string())
    })
}

/// Canonical layout of a parsed file, keeping every comment (in order, on its own line or at
/// the end of a line as in the source). Idempotent.
pub fn format_file(file: &File) -> String {
    let mut f = Fmt::new(file);
    for (i, item) in file.items.iter().enumerate() {
        let span = match item {
            Item::Import(x) => x.span,
            Item::Platform(x) => x.span,
            Item::Program(x) => x.span,
        };
        if i > 0 {
            f.blank_before(span.start);
        }
        f.flush(span.start);
        match item {
            Item::Import(x) => f.line(format!("import \"{}\"", x.path)),
            Item::Platform(p) => f.platform(p),
            Item::Program(p) => f.program(p),
        }
    }
    f.flush(u32::MAX);
    let mut out = f.lines.join("\n");
    while out.ends_with('\n') {
        out.pop();
    }
    if !out.is_empty() {
        out.push('\n');
    }
    out
}

/// Parse + format; Err(diagnostics) if the source has syntax errors (never format broken code).
pub fn format_source(src: &str) -> Result<String, Vec<Diagnostic>> {
    let mut next_id = 0;
    let (file, diags) = crate::syntax::parser::parse_file(src, FileId(0), &mut next_id);
    if diags.iter().any(|d| d.is_error()) {
        return Err(diags);
    }
    let prev = SOURCE.with(|s| s.replace(Some(src.to_string())));
    let out = format_file(&file);
    SOURCE.with(|s| s.replace(prev));
    Ok(out)
}

enum Event<'a> {
    Comment(&'a Comment),
    Blank,
}

struct Fmt<'a> {
    lines: Vec<String>,
    indent: usize,
    events: Vec<(u32, Event<'a>)>,
    next: usize,
    /// The last line ends in a comment nothing may follow: a line comment, or a line that is
    /// a comment of its own. (A trailing block comment may be followed by another comment:
    /// `import "mindart" /* x */ // y` keeps both on the line.)
    last_has_comment: bool,
}

impl<'a> Fmt<'a> {
    fn new(file: &'a File) -> Self {
        let mut events: Vec<(u32, Event<'a>)> = file
            .comments
            .iter()
            .map(|c| (c.span.start, Event::Comment(c)))
            .chain(file.blank_lines.iter().map(|&b| (b, Event::Blank)))
            .collect();
        events.sort_by_key(|e| e.0);
        Fmt {
            lines: Vec::new(),
            indent: 0,
            events,
            next: 0,
            last_has_comment: false,
        }
    }

    fn line(&mut self, s: String) {
        self.lines
            .push(format!("{}{}", "    ".repeat(self.indent), s));
        self.last_has_comment = false;
    }

    /// One blank line, unless the output is at its start, after a blank or after a `{`.
    fn blank(&mut self) {
        match self.lines.last() {
            Some(l) if !l.is_empty() && !l.ends_with('{') => self.lines.push(String::new()),
            _ => {}
        }
        self.last_has_comment = false;
    }

    /// Emit the comments and blank lines that come before source offset `pos`.
    fn flush(&mut self, pos: u32) {
        while let Some((at, ev)) = self.events.get(self.next) {
            if *at >= pos {
                break;
            }
            self.next += 1;
            match ev {
                Event::Blank => self.blank(),
                Event::Comment(c) => {
                    let text = c.text.trim_end().to_string();
                    let can_trail = !c.own_line
                        && !self.last_has_comment
                        && self.lines.last().is_some_and(|l| !l.trim().is_empty());
                    if can_trail {
                        if let Some(l) = self.lines.last_mut() {
                            l.push_str("  ");
                            l.push_str(&text);
                        }
                        // Only a line comment ends the line. A block comment spanning lines
                        // does not: a comment after its `*/` trails it again on the next run
                        // (issue 18 campaign: moving it to its own line attached it to the
                        // next item, and the second run added a blank line before it).
                        self.last_has_comment = text.starts_with("//");
                    } else {
                        self.line(text);
                        // An own-line comment is a line of its own: nothing may trail it.
                        self.last_has_comment = true;
                    }
                }
            }
        }
    }

    /// Close a `{` opened by the line before the body: comments up to `end` go inside.
    fn close(&mut self, end: u32, text: &str) {
        self.flush(end.saturating_sub(1));
        if self.lines.last().is_some_and(|l| l.is_empty()) {
            self.lines.pop();
        }
        self.indent = self.indent.saturating_sub(1);
        self.line(text.to_string());
    }

    fn platform(&mut self, p: &Platform) {
        self.line(format!("platform {} {{", p.name.name));
        self.indent += 1;
        for m in &p.members {
            let (span, text) = match m {
                PlatformMember::Sensor(s) => {
                    (s.span, format!("sensor {}: {}", s.name.name, ty(&s.ty)))
                }
                PlatformMember::Actuator(a) => (
                    a.span,
                    format!("actuator {}({})", a.name.name, formals(&a.params)),
                ),
                PlatformMember::Device(d) => {
                    let mut t = format!("device {}", d.name.name);
                    if d.stateful {
                        t.push_str(" stateful");
                    }
                    if let Some(r) = &d.restore {
                        t.push_str(&format!(" restore {}", expr(r)));
                    }
                    (d.span, t)
                }
                PlatformMember::Param(x) => (x.span, param(x)),
                PlatformMember::Op(o) => {
                    let mut t = format!("op {}({})", o.name.name, formals(&o.params));
                    if let Some(r) = &o.ret {
                        t.push_str(&format!(" -> {}", ty(r)));
                    }
                    if !o.uses.is_empty() {
                        t.push_str(&format!(" uses {}", names(&o.uses)));
                    }
                    if let Some(e) = &o.takes {
                        t.push_str(&format!(" takes {}", expr(e)));
                    }
                    if o.atomic {
                        t.push_str(" atomic");
                    }
                    (o.span, t)
                }
            };
            self.flush(span.start);
            self.line(text);
        }
        self.close(p.span.end, "}");
    }

    fn program(&mut self, p: &Program) {
        self.line(format!("program {} on {} {{", p.name.name, p.platform.name));
        self.indent += 1;
        let mut after_state = false;
        for m in &p.members {
            let span = match m {
                ProgramMember::Param(x) => x.span,
                ProgramMember::Var(x) => x.span,
                ProgramMember::Resource(x) => x.span,
                ProgramMember::State(x) => x.span,
            };
            let is_state = matches!(m, ProgramMember::State(_));
            if after_state || is_state {
                // States are set apart from what precedes and follows them.
                self.blank_before(span.start);
            }
            self.flush(span.start);
            match m {
                ProgramMember::Param(x) => self.line(param(x)),
                ProgramMember::Var(v) => {
                    let mut t = format!("var {}: {}", v.name.name, ty(&v.ty));
                    if let Some(e) = &v.init {
                        t.push_str(&format!(" = {}", expr(e)));
                    }
                    self.line(t);
                }
                ProgramMember::Resource(r) => self.line(format!(
                    "resource {}: {}",
                    r.device.name,
                    r.protocol.as_str()
                )),
                ProgramMember::State(s) => self.state(s),
            }
            after_state = is_state;
        }
        self.close(p.span.end, "}");
    }

    /// A forced blank line before a node, placed before the comments that lead into it.
    fn blank_before(&mut self, start: u32) {
        // Comments that trail the previous line stay there; the blank goes after them.
        while let Some((at, Event::Comment(c))) = self.events.get(self.next) {
            if *at >= start || c.own_line {
                break;
            }
            self.flush(*at + 1);
        }
        self.blank();
    }

    fn state(&mut self, s: &StateDecl) {
        let init = if s.initial { "initial " } else { "" };
        self.line(format!("{init}state {} {{", s.name.name));
        self.indent += 1;
        for (i, b) in s.behaviors.iter().enumerate() {
            if i > 0 {
                self.blank_before(b.span.start);
            }
            self.flush(b.span.start);
            self.behavior(b);
        }
        self.close(s.span.end, "}");
    }

    fn behavior(&mut self, b: &Behavior) {
        let mut t = format!("behavior {} priority {}", b.name.name, b.priority);
        if let Some(tr) = &b.trigger {
            match &tr.kind {
                TriggerKind::When(e) => t.push_str(&format!(" when {}", expr(e))),
                TriggerKind::Every { period, when } => {
                    t.push_str(&format!(" every {}", expr(period)));
                    if let Some(w) = when {
                        t.push_str(&format!(" when {}", expr(w)));
                    }
                }
                TriggerKind::After(d) => t.push_str(&format!(" after {}", expr(d))),
                TriggerKind::Always => t.push_str(" always"),
            }
        }
        if let Some(d) = &b.deadline {
            t.push_str(&format!(" deadline {}", expr(d)));
        }
        if !b.preserves.is_empty() {
            t.push_str(&format!(" preserves {}", names(&b.preserves)));
        }
        t.push_str(" {");
        self.line(t);
        self.body(&b.body, "}");
    }

    /// The statements of a block whose `{` ends the line just written, then `closing`.
    fn body(&mut self, b: &Block, closing: &str) {
        self.indent += 1;
        for s in &b.stmts {
            self.flush(s.span.start);
            self.stmt(s, "");
        }
        self.close(b.span.end, closing);
    }

    /// Like [`Fmt::body`] but leaves the closing line to the caller (`} else ...`).
    fn body_open(&mut self, b: &Block) {
        self.indent += 1;
        for s in &b.stmts {
            self.flush(s.span.start);
            self.stmt(s, "");
        }
        self.flush(b.span.end.saturating_sub(1));
        if self.lines.last().is_some_and(|l| l.is_empty()) {
            self.lines.pop();
        }
        self.indent = self.indent.saturating_sub(1);
    }

    fn stmt(&mut self, s: &Stmt, prefix: &str) {
        match &s.kind {
            StmtKind::Let { name, ty: t, value } => {
                let ann = t
                    .as_ref()
                    .map(|t| format!(": {}", ty(t)))
                    .unwrap_or_default();
                self.line(format!("let {}{ann} = {}", name.name, expr(value)));
            }
            StmtKind::Assign { target, value } => {
                self.line(format!("{} = {}", target.name, expr(value)))
            }
            StmtKind::Expr(e) => self.line(expr(e)),
            StmtKind::For { call, duration } => {
                self.line(format!("{} for {}", expr(call), expr(duration)))
            }
            StmtKind::Wait(e) => self.line(format!("wait {}", expr(e))),
            StmtKind::WaitUntil(e) => self.line(format!("wait until {}", expr(e))),
            StmtKind::If { cond, then, els } => {
                self.line(format!("{prefix}if {} {{", expr(cond)));
                self.else_chain(then, els);
            }
            StmtKind::IfLet {
                name,
                value,
                then,
                els,
            } => {
                self.line(format!("{prefix}if let {} = {} {{", name.name, expr(value)));
                self.else_chain(then, els);
            }
            StmtKind::Loop(b) => {
                self.line("loop {".to_string());
                self.body(b, "}");
            }
            StmtKind::Repeat { count, body } => {
                self.line(format!("repeat {} {{", expr(count)));
                self.body(body, "}");
            }
            StmtKind::Lock { resources, body } => {
                self.line(format!("lock {} {{", names(resources)));
                self.body(body, "}");
            }
            StmtKind::Goto(n) => self.line(format!("goto {}", n.name)),
        }
    }

    fn else_chain(&mut self, then: &Block, els: &Option<Box<Else>>) {
        match els.as_deref() {
            None => self.body(then, "}"),
            Some(Else::Block(b)) => {
                self.body_open(then);
                self.line("} else {".to_string());
                self.body(b, "}");
            }
            Some(Else::If(s)) => {
                self.body_open(then);
                self.stmt(s, "} else ");
            }
        }
    }
}

fn param(p: &ParamDecl) -> String {
    format!(
        "param {}: {} = {}",
        p.name.name,
        ty(&p.ty),
        expr(&p.default)
    )
}

fn names(ns: &[Ident]) -> String {
    ns.iter()
        .map(|n| n.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

fn formals(ps: &[FormalParam]) -> String {
    ps.iter()
        .map(|p| format!("{}: {}", p.name.name, ty(&p.ty)))
        .collect::<Vec<_>>()
        .join(", ")
}

fn ty(t: &TypeExpr) -> String {
    match &t.kind {
        TypeExprKind::Named(n) => n.name.clone(),
        TypeExprKind::Option(e) => format!("option<{}>", ty(e)),
        TypeExprKind::Stack { elem, capacity, .. } => format!("stack<{}, {capacity}>", ty(elem)),
    }
}

/// A number as text that parses back to the same value: Display never uses an exponent and
/// prints the shortest digits that round-trip.
fn real(v: f64) -> String {
    let s = format!("{v}");
    if s.contains('.') {
        s
    } else {
        format!("{s}.0")
    }
}

fn list(es: &[Expr]) -> String {
    es.iter().map(expr).collect::<Vec<_>>().join(", ")
}

/// An expression on one line, exactly as the AST has it.
pub fn expr(e: &Expr) -> String {
    match &e.kind {
        ExprKind::Int(v) => spelled(e.span, "").unwrap_or_else(|| v.to_string()),
        ExprKind::Real(v) => spelled(e.span, "")
            .filter(|t| t.contains('.'))
            .unwrap_or_else(|| real(*v)),
        ExprKind::Quantity { value, unit } => {
            spelled(e.span, unit.as_str()).unwrap_or_else(|| format!("{value}{}", unit.as_str()))
        }
        ExprKind::Bool(b) => b.to_string(),
        ExprKind::None => "none".to_string(),
        ExprKind::Color(c) => format!("#{c}"),
        ExprKind::Tuple(es) => format!("({})", list(es)),
        ExprKind::Paren(e) => format!("({})", expr(e)),
        ExprKind::Name(n) => n.name.clone(),
        ExprKind::Field { base, field } => format!("{}.{}", expr(base), field.name),
        ExprKind::Unary {
            op: UnOp::Not,
            operand,
        } => format!("not {}", expr(operand)),
        ExprKind::Unary {
            op: UnOp::Neg,
            operand,
        } => format!("-{}", expr(operand)),
        ExprKind::Binary { op, lhs, rhs } => format!("{} {} {}", expr(lhs), op.as_str(), expr(rhs)),
        ExprKind::Call { callee, args } => format!("{}({})", callee.name, list(args)),
        ExprKind::Method { recv, method, args } => {
            format!("{}.{}({})", expr(recv), method.name, list(args))
        }
    }
}
