//! The MBL parser: source text to [`ast::File`], with every syntax error it can find (E01xx).
//!
//! The grammar is `mbl.pest` (normative). A file is first parsed whole; only if that fails
//! does the recovery loop run: it cuts the source into items, members, behaviors and
//! statements at their boundaries (using the bracket structure from [`super::lexer`]),
//! parses each piece with its own entry rule, reports each failing piece once, and keeps
//! every piece that parsed. It knows nothing of names, types or the IR.

use crate::diag::{Applicability, Diagnostic};
use crate::source::{FileId, Span};
use crate::syntax::ast::{self, *};
use crate::syntax::lexer::{self, Lexed, Tok, TokKind};
use pest::iterators::Pair;
use pest::Parser as _;

#[derive(pest_derive::Parser)]
#[grammar = "syntax/mbl.pest"]
struct MblParser;

/// Expressions nested deeper than this are refused (E0110).
pub const MAX_EXPR_DEPTH: usize = 128;

/// Words the grammar spells as keywords (`kw_*` rules) without reserving them: `on` (only
/// after `program NAME`) and the type constructors `option` and `stack` (only before `<`).
/// An editor highlights them with [`KEYWORDS`].
pub const CONTEXTUAL_KEYWORDS: &[&str] = &["on", "option", "stack"];

/// Every reserved word (S-2). `on` is not among them: it is special only after
/// `program NAME`, so the platform's `actuator beacon(on: bool)` keeps its natural name.
pub const KEYWORDS: &[&str] = &[
    "import",
    "platform",
    "program",
    "sensor",
    "actuator",
    "device",
    "stateful",
    "restore",
    "param",
    "op",
    "uses",
    "takes",
    "atomic",
    "var",
    "resource",
    "none",
    "inherit",
    "ceiling",
    "initial",
    "state",
    "behavior",
    "priority",
    "when",
    "every",
    "after",
    "always",
    "deadline",
    "preserves",
    "let",
    "if",
    "else",
    "loop",
    "repeat",
    "lock",
    "goto",
    "wait",
    "until",
    "for",
    "true",
    "false",
    "not",
    "and",
    "or",
];

pub fn is_keyword(w: &str) -> bool {
    KEYWORDS.contains(&w)
}

/// Parse one file. Always returns a File (with whatever items could be recovered) and every
/// syntax error found. ExprIds are taken from `*next_id` and incremented, so ids stay unique
/// across all files of a compilation.
pub fn parse_file(src: &str, file: FileId, next_id: &mut u32) -> (ast::File, Vec<Diagnostic>) {
    // The whole-file attempt runs without pest's error detail (it roughly halves the parse
    // time); its error is never shown, because a failing file goes through recovery below,
    // which re-parses the pieces with detail on.
    let lexed = lexer::lex(src, file);
    let whole = Span::new(file, 0, src.len());
    let too_deep = lexed.diags.iter().any(|d| d.code == "E0110");
    if !too_deep {
        if let Ok(mut pairs) = MblParser::parse(Rule::file, src) {
            let mut b = Builder::new(file, 0, next_id);
            let mut items = Vec::new();
            if let Some(f) = pairs.next() {
                for p in f.into_inner() {
                    if let Some(it) = b.item(p) {
                        items.push(it);
                    }
                }
            }
            let diags = b.diags;
            let f = ast::File {
                items,
                comments: lexed.comments,
                blank_lines: lexed.blank_lines,
                span: whole,
            };
            return (f, diags);
        }
    }
    let _detail = ErrorDetail::on();
    let mut r = Recovery {
        src,
        file,
        lexed: &lexed,
        next_id,
        diags: Vec::new(),
    };
    let items = if too_deep {
        Vec::new()
    } else {
        r.items(0, src.len())
    };
    let mut diags = r.diags;
    diags.extend(lexed.diags.iter().cloned());
    crate::diag::sort(&mut diags);
    let f = ast::File {
        items,
        comments: lexed.comments.clone(),
        blank_lines: lexed.blank_lines.clone(),
        span: whole,
    };
    (f, diags)
}

/// Parse a lone expression (used for `--set name=value` on the command line).
pub fn parse_expr(
    src: &str,
    file: FileId,
    next_id: &mut u32,
) -> Result<ast::Expr, Vec<Diagnostic>> {
    let _detail = ErrorDetail::on();
    let lexed = lexer::lex(src, file);
    if !lexed.diags.is_empty() {
        return Err(lexed.diags);
    }
    match MblParser::parse(Rule::expr_only, src) {
        Ok(mut pairs) => {
            let mut b = Builder::new(file, 0, next_id);
            let e = pairs
                .next()
                .and_then(|p| p.into_inner().find(|q| q.as_rule() == Rule::expr))
                .map(|p| b.expr(p));
            match e {
                Some(e) if b.diags.is_empty() => Ok(e),
                _ => Err(b.diags),
            }
        }
        Err(e) => Err(vec![error_diag(&e, src, file, &lexed, 0)]),
    }
}

/// Holds pest's error detail on while any parse that reports pest errors runs.
///
/// pest reads one process-wide flag when a parse starts. The fast whole-file attempt leaves it
/// alone, so it runs without detail whenever no recovery is in progress; a recovery (or a lone
/// expression parse) switches it on for its whole duration. Counting the holders under one
/// lock keeps the flag on while any of them, on any thread, still parses: otherwise one
/// finishing recovery could switch detail off under another and change its diagnostics.
struct ErrorDetail;

static DETAIL_HOLDERS: std::sync::Mutex<usize> = std::sync::Mutex::new(0);

impl ErrorDetail {
    fn on() -> ErrorDetail {
        let mut n = DETAIL_HOLDERS.lock().unwrap_or_else(|e| e.into_inner());
        *n += 1;
        pest::set_error_detail(true);
        ErrorDetail
    }
}

impl Drop for ErrorDetail {
    fn drop(&mut self) {
        let mut n = DETAIL_HOLDERS.lock().unwrap_or_else(|e| e.into_inner());
        *n = n.saturating_sub(1);
        if *n == 0 {
            pest::set_error_detail(false);
        }
    }
}

// -----------------------------------------------------------------------------------------
// Building the AST from pest pairs.

struct Builder<'a> {
    file: FileId,
    /// Offset of the parsed piece in the file (recovery parses pieces on their own).
    base: usize,
    next_id: &'a mut u32,
    diags: Vec<Diagnostic>,
    /// Current expression nesting, against [`MAX_EXPR_DEPTH`].
    depth: usize,
    too_deep: bool,
}

struct BehaviorHead {
    name: Ident,
    priority: u32,
    priority_span: Span,
    trigger: Option<Trigger>,
    deadline: Option<Expr>,
    preserves: Vec<Ident>,
    span: Span,
}

fn kids(p: Pair<'_, Rule>) -> Vec<Pair<'_, Rule>> {
    p.into_inner().collect()
}

fn has(ps: &[Pair<'_, Rule>], r: Rule) -> bool {
    ps.iter().any(|p| p.as_rule() == r)
}

fn first<'i>(ps: &[Pair<'i, Rule>], r: Rule) -> Option<Pair<'i, Rule>> {
    ps.iter().find(|p| p.as_rule() == r).cloned()
}

fn all<'i>(ps: &[Pair<'i, Rule>], r: Rule) -> Vec<Pair<'i, Rule>> {
    ps.iter().filter(|p| p.as_rule() == r).cloned().collect()
}

impl<'a> Builder<'a> {
    fn new(file: FileId, base: usize, next_id: &'a mut u32) -> Self {
        Builder {
            file,
            base,
            next_id,
            diags: Vec::new(),
            depth: 0,
            too_deep: false,
        }
    }

    /// The pair's span without the layout pest's implicit whitespace may leave at its end
    /// (an optional tail that matched nothing): a declaration's span ends at its last token.
    fn span(&self, p: &Pair<'_, Rule>) -> Span {
        let s = p.as_span();
        let trailing = s.as_str().len() - s.as_str().trim_end().len();
        let end = (s.end() - trailing).max(s.start());
        Span::new(self.file, self.base + s.start(), self.base + end)
    }

    fn id(&mut self) -> ExprId {
        let id = ExprId(*self.next_id);
        *self.next_id = self.next_id.wrapping_add(1);
        id
    }

    fn mk(&mut self, kind: ExprKind, span: Span) -> Expr {
        Expr {
            id: self.id(),
            kind,
            span,
        }
    }

    /// Placeholder for a piece the grammar guarantees; never reached on a successful parse.
    fn missing_ident(&self, at: Span) -> Ident {
        Ident {
            name: String::new(),
            span: at,
        }
    }

    fn ident(&self, p: &Pair<'_, Rule>) -> Ident {
        Ident {
            name: p.as_str().to_string(),
            span: self.span(p),
        }
    }

    fn nth_ident(&self, ps: &[Pair<'_, Rule>], n: usize, at: Span) -> Ident {
        all(ps, Rule::ident)
            .get(n)
            .map(|p| self.ident(p))
            .unwrap_or_else(|| self.missing_ident(at))
    }

    fn opt_expr(&mut self, p: Option<Pair<'_, Rule>>) -> Option<Expr> {
        p.map(|p| self.expr(p))
    }

    fn expr_or_dummy(&mut self, p: Option<Pair<'_, Rule>>, at: Span) -> Expr {
        match p {
            Some(p) => self.expr(p),
            None => self.mk(ExprKind::Int(0), at),
        }
    }

    fn item(&mut self, p: Pair<'_, Rule>) -> Option<Item> {
        match p.as_rule() {
            Rule::import => Some(Item::Import(self.import(p))),
            Rule::platform => self.platform(p).map(Item::Platform),
            Rule::program => self.program(p).map(Item::Program),
            _ => None,
        }
    }

    fn import(&mut self, p: Pair<'_, Rule>) -> Import {
        let span = self.span(&p);
        let ps = kids(p);
        let (path, path_span) = match first(&ps, Rule::string) {
            Some(s) => {
                let sp = self.span(&s);
                let inner = s.into_inner().next().map(|i| i.as_str().to_string());
                (inner.unwrap_or_default(), sp)
            }
            None => (String::new(), span),
        };
        Import {
            path,
            path_span,
            span,
        }
    }

    fn platform_head(&mut self, p: Pair<'_, Rule>) -> Ident {
        let at = self.span(&p);
        self.nth_ident(&kids(p), 0, at)
    }

    fn platform(&mut self, p: Pair<'_, Rule>) -> Option<Platform> {
        let span = self.span(&p);
        let ps = kids(p);
        let name = first(&ps, Rule::platform_head)
            .map(|h| self.platform_head(h))
            .unwrap_or_else(|| self.missing_ident(span));
        let members = ps
            .into_iter()
            .filter_map(|m| self.platform_member(m))
            .collect();
        Some(Platform {
            name,
            members,
            span,
        })
    }

    fn platform_member(&mut self, p: Pair<'_, Rule>) -> Option<PlatformMember> {
        let span = self.span(&p);
        let rule = p.as_rule();
        let ps = kids(p);
        Some(match rule {
            Rule::sensor => PlatformMember::Sensor(SensorDecl {
                name: self.nth_ident(&ps, 0, span),
                ty: self.type_or_dummy(first(&ps, Rule::type_expr), span),
                span,
            }),
            Rule::actuator => PlatformMember::Actuator(ActuatorDecl {
                name: self.nth_ident(&ps, 0, span),
                params: self.formals(first(&ps, Rule::formals)),
                span,
            }),
            Rule::device => PlatformMember::Device(DeviceDecl {
                name: self.nth_ident(&ps, 0, span),
                stateful: has(&ps, Rule::kw_stateful),
                restore: self.opt_expr(first(&ps, Rule::expr)),
                span,
            }),
            Rule::param => PlatformMember::Param(self.param(&ps, span)),
            Rule::op => {
                let ret = first(&ps, Rule::op_ret)
                    .and_then(|r| r.into_inner().find(|q| q.as_rule() == Rule::type_expr))
                    .map(|t| self.type_expr(t));
                let uses = first(&ps, Rule::op_uses)
                    .and_then(|u| u.into_inner().find(|q| q.as_rule() == Rule::ident_list))
                    .map(|l| self.ident_list(l))
                    .unwrap_or_default();
                let takes_pair = first(&ps, Rule::op_takes)
                    .and_then(|t| t.into_inner().find(|q| q.as_rule() == Rule::expr));
                let takes = self.opt_expr(takes_pair);
                PlatformMember::Op(OpDecl {
                    name: self.nth_ident(&ps, 0, span),
                    params: self.formals(first(&ps, Rule::formals)),
                    ret,
                    uses,
                    takes,
                    atomic: has(&ps, Rule::kw_atomic),
                    span,
                })
            }
            _ => return None,
        })
    }

    fn param(&mut self, ps: &[Pair<'_, Rule>], span: Span) -> ParamDecl {
        ParamDecl {
            name: self.nth_ident(ps, 0, span),
            ty: self.type_or_dummy(first(ps, Rule::type_expr), span),
            default: self.expr_or_dummy(first(ps, Rule::expr), span),
            span,
        }
    }

    fn formals(&mut self, p: Option<Pair<'_, Rule>>) -> Vec<FormalParam> {
        let Some(p) = p else { return Vec::new() };
        kids(p)
            .into_iter()
            .filter(|f| f.as_rule() == Rule::formal)
            .map(|f| {
                let span = self.span(&f);
                let ps = kids(f);
                FormalParam {
                    name: self.nth_ident(&ps, 0, span),
                    ty: self.type_or_dummy(first(&ps, Rule::type_expr), span),
                    span,
                }
            })
            .collect()
    }

    fn ident_list(&mut self, p: Pair<'_, Rule>) -> Vec<Ident> {
        kids(p)
            .iter()
            .filter(|i| i.as_rule() == Rule::ident)
            .map(|i| self.ident(i))
            .collect()
    }

    fn program_head(&mut self, p: Pair<'_, Rule>) -> (Ident, Ident) {
        let at = self.span(&p);
        let ps = kids(p);
        (self.nth_ident(&ps, 0, at), self.nth_ident(&ps, 1, at))
    }

    fn program(&mut self, p: Pair<'_, Rule>) -> Option<Program> {
        let span = self.span(&p);
        let ps = kids(p);
        let (name, platform) = match first(&ps, Rule::program_head) {
            Some(h) => self.program_head(h),
            None => (self.missing_ident(span), self.missing_ident(span)),
        };
        let members = ps
            .into_iter()
            .filter_map(|m| self.program_member(m))
            .collect();
        Some(Program {
            name,
            platform,
            members,
            span,
        })
    }

    fn program_member(&mut self, p: Pair<'_, Rule>) -> Option<ProgramMember> {
        let span = self.span(&p);
        let rule = p.as_rule();
        if rule == Rule::state {
            return Some(ProgramMember::State(self.state(p)));
        }
        let ps = kids(p);
        Some(match rule {
            Rule::param => ProgramMember::Param(self.param(&ps, span)),
            Rule::var => ProgramMember::Var(VarDecl {
                name: self.nth_ident(&ps, 0, span),
                ty: self.type_or_dummy(first(&ps, Rule::type_expr), span),
                init: self.opt_expr(first(&ps, Rule::expr)),
                span,
            }),
            Rule::resource => {
                let proto = first(&ps, Rule::protocol);
                let protocol_span = proto.as_ref().map(|q| self.span(q)).unwrap_or(span);
                let protocol = match proto.map(|q| q.as_str().to_string()).as_deref() {
                    Some("inherit") => Protocol::Inherit,
                    Some("ceiling") => Protocol::Ceiling,
                    _ => Protocol::None,
                };
                ProgramMember::Resource(ResourceDecl {
                    device: self.nth_ident(&ps, 0, span),
                    protocol,
                    protocol_span,
                    span,
                })
            }
            _ => return None,
        })
    }

    fn state_head(&mut self, p: Pair<'_, Rule>) -> (bool, Ident) {
        let at = self.span(&p);
        let ps = kids(p);
        (has(&ps, Rule::kw_initial), self.nth_ident(&ps, 0, at))
    }

    fn state(&mut self, p: Pair<'_, Rule>) -> StateDecl {
        let span = self.span(&p);
        let ps = kids(p);
        let (initial, name) = match first(&ps, Rule::state_head) {
            Some(h) => self.state_head(h),
            None => (false, self.missing_ident(span)),
        };
        let behaviors = all(&ps, Rule::behavior)
            .into_iter()
            .map(|b| self.behavior(b))
            .collect();
        StateDecl {
            name,
            initial,
            behaviors,
            span,
        }
    }

    fn behavior(&mut self, p: Pair<'_, Rule>) -> Behavior {
        let span = self.span(&p);
        let ps = kids(p);
        let head = match first(&ps, Rule::behavior_head) {
            Some(h) => self.behavior_head(h),
            None => BehaviorHead {
                name: self.missing_ident(span),
                priority: 0,
                priority_span: span,
                trigger: None,
                deadline: None,
                preserves: Vec::new(),
                span,
            },
        };
        let body = match first(&ps, Rule::block) {
            Some(b) => self.block(b),
            None => Block {
                stmts: Vec::new(),
                span,
            },
        };
        assemble_behavior(head, body)
    }

    fn behavior_head(&mut self, p: Pair<'_, Rule>) -> BehaviorHead {
        let span = self.span(&p);
        let ps = kids(p);
        let name = self.nth_ident(&ps, 0, span);
        let (priority, priority_span) = match first(&ps, Rule::priority) {
            Some(q) => {
                let sp = self.span(&q);
                let v = match q.as_str().parse::<u32>() {
                    Ok(v) => v,
                    Err(_) => {
                        self.diags.push(
                            Diagnostic::error(
                                "E0107",
                                "priority number too large",
                                sp,
                                format!("must be at most {}", u32::MAX),
                            )
                            .with_help(
                                "priorities only need to be unique and ordered: use a small number",
                            ),
                        );
                        0
                    }
                };
                (v, sp)
            }
            None => (0, span),
        };
        let mut trigger: Option<Trigger> = None;
        let mut deadline: Option<(Expr, Span)> = None;
        let mut preserves: Option<(Vec<Ident>, Span)> = None;
        for c in ps {
            let csp = self.span(&c);
            match c.as_rule() {
                Rule::trigger => {
                    let t = self.trigger(c);
                    if let Some(prev) = &trigger {
                        self.diags.push(repeated_clause("trigger", csp, prev.span));
                    } else {
                        trigger = Some(t);
                    }
                }
                Rule::deadline => {
                    let e = c.into_inner().find(|q| q.as_rule() == Rule::expr);
                    let e = self.expr_or_dummy(e, csp);
                    if let Some((_, prev)) = &deadline {
                        self.diags.push(repeated_clause("deadline", csp, *prev));
                    } else {
                        deadline = Some((e, csp));
                    }
                }
                Rule::preserves => {
                    let l = c
                        .into_inner()
                        .find(|q| q.as_rule() == Rule::ident_list)
                        .map(|l| self.ident_list(l))
                        .unwrap_or_default();
                    if let Some((_, prev)) = &preserves {
                        self.diags.push(repeated_clause("preserves", csp, *prev));
                    } else {
                        preserves = Some((l, csp));
                    }
                }
                _ => {}
            }
        }
        BehaviorHead {
            name,
            priority,
            priority_span,
            trigger,
            deadline: deadline.map(|d| d.0),
            preserves: preserves.map(|p| p.0).unwrap_or_default(),
            span,
        }
    }

    fn trigger(&mut self, p: Pair<'_, Rule>) -> Trigger {
        let span = self.span(&p);
        let inner = p.into_inner().next();
        let kind = match inner {
            Some(t) if t.as_rule() == Rule::when_trigger => {
                let e = t.into_inner().find(|q| q.as_rule() == Rule::expr);
                TriggerKind::When(self.expr_or_dummy(e, span))
            }
            Some(t) if t.as_rule() == Rule::every_trigger => {
                let es = all(&kids(t), Rule::expr);
                let mut it = es.into_iter();
                let period = self.expr_or_dummy(it.next(), span);
                let when = self.opt_expr(it.next());
                TriggerKind::Every { period, when }
            }
            Some(t) if t.as_rule() == Rule::after_trigger => {
                let e = t.into_inner().find(|q| q.as_rule() == Rule::expr);
                TriggerKind::After(self.expr_or_dummy(e, span))
            }
            _ => TriggerKind::Always,
        };
        Trigger { kind, span }
    }

    fn type_or_dummy(&mut self, p: Option<Pair<'_, Rule>>, at: Span) -> TypeExpr {
        match p {
            Some(p) => self.type_expr(p),
            None => TypeExpr {
                kind: TypeExprKind::Named(self.missing_ident(at)),
                span: at,
            },
        }
    }

    fn type_expr(&mut self, p: Pair<'_, Rule>) -> TypeExpr {
        let span = self.span(&p);
        let Some(inner) = p.into_inner().next() else {
            return self.type_or_dummy(None, span);
        };
        let rule = inner.as_rule();
        let ps = kids(inner);
        let kind = match rule {
            Rule::option_type => TypeExprKind::Option(Box::new(
                self.type_or_dummy(first(&ps, Rule::type_expr), span),
            )),
            Rule::stack_type => {
                let elem = Box::new(self.type_or_dummy(first(&ps, Rule::type_expr), span));
                let (capacity, capacity_span) = match first(&ps, Rule::capacity) {
                    Some(c) => {
                        let sp = self.span(&c);
                        match c.as_str().parse::<u32>() {
                            Ok(v) => (v, sp),
                            Err(_) => {
                                self.diags.push(
                                    Diagnostic::error(
                                        "E0107",
                                        "stack capacity too large",
                                        sp,
                                        format!("must be at most {}", u32::MAX),
                                    )
                                    .with_help(
                                        "a stack is allocated statically: give a small capacity",
                                    ),
                                );
                                (0, sp)
                            }
                        }
                    }
                    None => (0, span),
                };
                TypeExprKind::Stack {
                    elem,
                    capacity,
                    capacity_span,
                }
            }
            _ => TypeExprKind::Named(self.nth_ident(&ps, 0, span)),
        };
        TypeExpr { kind, span }
    }

    // --- statements

    fn block(&mut self, p: Pair<'_, Rule>) -> Block {
        let span = self.span(&p);
        let stmts = kids(p).into_iter().filter_map(|s| self.stmt(s)).collect();
        Block { stmts, span }
    }

    fn block_or_empty(&mut self, p: Option<Pair<'_, Rule>>, at: Span) -> Block {
        match p {
            Some(b) => self.block(b),
            None => Block {
                stmts: Vec::new(),
                span: at,
            },
        }
    }

    fn else_part(&mut self, p: Option<Pair<'_, Rule>>) -> Option<Box<Else>> {
        let p = p?;
        let inner = p.into_inner().find(|q| q.as_rule() != Rule::kw_else)?;
        if inner.as_rule() == Rule::block {
            return Some(Box::new(Else::Block(self.block(inner))));
        }
        self.stmt(inner).map(|s| Box::new(Else::If(s)))
    }

    fn stmt(&mut self, p: Pair<'_, Rule>) -> Option<Stmt> {
        let span = self.span(&p);
        let rule = p.as_rule();
        let ps = kids(p);
        let kind = match rule {
            Rule::let_stmt => StmtKind::Let {
                name: self.nth_ident(&ps, 0, span),
                ty: first(&ps, Rule::type_expr).map(|t| self.type_expr(t)),
                value: self.expr_or_dummy(first(&ps, Rule::expr), span),
            },
            Rule::if_let => StmtKind::IfLet {
                name: self.nth_ident(&ps, 0, span),
                value: self.expr_or_dummy(first(&ps, Rule::expr), span),
                then: self.block_or_empty(first(&ps, Rule::block), span),
                els: self.else_part(first(&ps, Rule::else_part)),
            },
            Rule::if_stmt => StmtKind::If {
                cond: self.expr_or_dummy(first(&ps, Rule::expr), span),
                then: self.block_or_empty(first(&ps, Rule::block), span),
                els: self.else_part(first(&ps, Rule::else_part)),
            },
            Rule::loop_stmt => StmtKind::Loop(self.block_or_empty(first(&ps, Rule::block), span)),
            Rule::repeat_stmt => StmtKind::Repeat {
                count: self.expr_or_dummy(first(&ps, Rule::expr), span),
                body: self.block_or_empty(first(&ps, Rule::block), span),
            },
            Rule::lock_stmt => StmtKind::Lock {
                resources: first(&ps, Rule::ident_list)
                    .map(|l| self.ident_list(l))
                    .unwrap_or_default(),
                body: self.block_or_empty(first(&ps, Rule::block), span),
            },
            Rule::goto_stmt => StmtKind::Goto(self.nth_ident(&ps, 0, span)),
            Rule::wait_until => {
                StmtKind::WaitUntil(self.expr_or_dummy(first(&ps, Rule::expr), span))
            }
            Rule::wait_stmt => StmtKind::Wait(self.expr_or_dummy(first(&ps, Rule::expr), span)),
            Rule::assign => StmtKind::Assign {
                target: self.nth_ident(&ps, 0, span),
                value: self.expr_or_dummy(first(&ps, Rule::expr), span),
            },
            Rule::expr_stmt => {
                let mut es = all(&ps, Rule::expr).into_iter();
                let call = self.expr_or_dummy(es.next(), span);
                if !matches!(call.kind, ExprKind::Call { .. } | ExprKind::Method { .. }) {
                    self.diags.push(
                        Diagnostic::error(
                            "E0101",
                            "expected a statement, found an expression",
                            call.span,
                            "only a call can stand alone as a statement",
                        )
                        .with_help("assign it (`x = ...`), test it (`if ... { }`), or remove it"),
                    );
                }
                match es.next() {
                    Some(d) => StmtKind::For {
                        call,
                        duration: self.expr(d),
                    },
                    None => StmtKind::Expr(call),
                }
            }
            _ => return None,
        };
        Some(Stmt { kind, span })
    }

    // --- expressions

    fn expr(&mut self, p: Pair<'_, Rule>) -> Expr {
        let span = self.span(&p);
        self.depth += 1;
        let e = if self.depth > MAX_EXPR_DEPTH {
            self.refuse_deep(span)
        } else {
            self.expr_inner(p, span)
        };
        self.depth -= 1;
        e
    }

    /// E0110 (once per piece) and a placeholder for the refused expression.
    fn refuse_deep(&mut self, span: Span) -> Expr {
        if !self.too_deep {
            self.too_deep = true;
            self.diags.push(
                Diagnostic::error(
                    "E0110",
                    "expression nested too deeply",
                    span,
                    format!("more than {MAX_EXPR_DEPTH} levels of nesting"),
                )
                .with_help("split the expression with `let` locals"),
            );
        }
        self.mk(ExprKind::Int(0), span)
    }

    fn expr_inner(&mut self, p: Pair<'_, Rule>, span: Span) -> Expr {
        match p.as_rule() {
            Rule::expr | Rule::and_expr | Rule::cmp_expr | Rule::add_expr | Rule::mul_expr => {
                let mut it = p.into_inner();
                let mut lhs = match it.next() {
                    Some(q) => self.expr(q),
                    None => return self.mk(ExprKind::Int(0), span),
                };
                let mut operands = 1;
                while let (Some(op), Some(r)) = (it.next(), it.next()) {
                    operands += 1;
                    if operands > MAX_EXPR_DEPTH {
                        // A longer chain would be a tree too deep for later passes.
                        return self.refuse_deep(span);
                    }
                    let op = binop(op.as_str());
                    let rhs = self.expr(r);
                    let sp = lhs.span.to(rhs.span);
                    lhs = self.mk(
                        ExprKind::Binary {
                            op,
                            lhs: Box::new(lhs),
                            rhs: Box::new(rhs),
                        },
                        sp,
                    );
                }
                lhs
            }
            Rule::unary => {
                let ps = kids(p);
                let ops: Vec<(UnOp, Span)> = ps
                    .iter()
                    .filter(|q| q.as_rule() == Rule::op_unary)
                    .map(|q| {
                        let op = if q.as_str().starts_with('-') {
                            UnOp::Neg
                        } else {
                            UnOp::Not
                        };
                        (op, self.span(q))
                    })
                    .collect();
                if ops.len() > MAX_EXPR_DEPTH {
                    return self.refuse_deep(span);
                }
                let mut e = self.expr_or_dummy(first(&ps, Rule::postfix), span);
                for (op, sp) in ops.into_iter().rev() {
                    let s = sp.to(e.span);
                    e = self.mk(
                        ExprKind::Unary {
                            op,
                            operand: Box::new(e),
                        },
                        s,
                    );
                }
                e
            }
            Rule::postfix => {
                let mut it = p.into_inner();
                let mut e = match it.next() {
                    Some(q) => self.expr(q),
                    None => return self.mk(ExprKind::Int(0), span),
                };
                let mut n = 0;
                for s in it {
                    n += 1;
                    if n > MAX_EXPR_DEPTH {
                        return self.refuse_deep(span);
                    }
                    let sp = e.span.to(self.span(&s));
                    let rule = s.as_rule();
                    let ps = kids(s);
                    let name = self.nth_ident(&ps, 0, sp);
                    e = if rule == Rule::method_suffix {
                        let args = self.args(first(&ps, Rule::args));
                        self.mk(
                            ExprKind::Method {
                                recv: Box::new(e),
                                method: name,
                                args,
                            },
                            sp,
                        )
                    } else {
                        self.mk(
                            ExprKind::Field {
                                base: Box::new(e),
                                field: name,
                            },
                            sp,
                        )
                    };
                }
                e
            }
            Rule::number => self.number(p, span),
            Rule::color => {
                let name = p.as_str().trim_start_matches('#').to_string();
                self.mk(ExprKind::Color(name), span)
            }
            Rule::kw_true => self.mk(ExprKind::Bool(true), span),
            Rule::kw_false => self.mk(ExprKind::Bool(false), span),
            Rule::kw_none => self.mk(ExprKind::None, span),
            Rule::name => {
                let ps = kids(p);
                let n = self.nth_ident(&ps, 0, span);
                match first(&ps, Rule::args) {
                    Some(a) => {
                        let args = self.args(Some(a));
                        self.mk(ExprKind::Call { callee: n, args }, span)
                    }
                    // The rule's span takes in the blanks skipped while looking for `(`.
                    None => {
                        let at = n.span;
                        self.mk(ExprKind::Name(n), at)
                    }
                }
            }
            Rule::paren_or_tuple => {
                let mut es: Vec<Expr> = kids(p).into_iter().map(|q| self.expr(q)).collect();
                if es.len() == 1 {
                    if let Some(e) = es.pop() {
                        return self.mk(ExprKind::Paren(Box::new(e)), span);
                    }
                }
                self.mk(ExprKind::Tuple(es), span)
            }
            _ => self.mk(ExprKind::Int(0), span),
        }
    }

    fn args(&mut self, p: Option<Pair<'_, Rule>>) -> Vec<Expr> {
        match p {
            Some(p) => kids(p).into_iter().map(|q| self.expr(q)).collect(),
            None => Vec::new(),
        }
    }

    fn number(&mut self, p: Pair<'_, Rule>, span: Span) -> Expr {
        let ps = kids(p);
        let digits = first(&ps, Rule::digits).map(|q| q.as_str()).unwrap_or("0");
        let frac = first(&ps, Rule::fraction).map(|q| q.as_str());
        let text = format!("{digits}{}", frac.unwrap_or(""));
        let too_large = |what: &str| {
            Diagnostic::error(
                "E0107",
                format!("{what} literal out of range"),
                span,
                "this number is too large",
            )
        };
        if let Some(suffix) = first(&ps, Rule::suffix) {
            let ssp = self.span(&suffix);
            let value = text.parse::<f64>().unwrap_or(f64::INFINITY);
            // S-4: the number of a quantity obeys the int bound too (a whole number above
            // 2^63-1 would not print back as written).
            let whole_too_big = frac.is_none() && text.parse::<i64>().is_err();
            match Unit::from_suffix(suffix.as_str()) {
                Some(unit) if whole_too_big => {
                    self.diags.push(too_large("quantity").with_help(format!(
                        "the number of a quantity is at most {} (64-bit); write the quantity \
                         in a larger unit",
                        i64::MAX
                    )));
                    // Keep the unit, so the error is not followed by a unit mismatch.
                    return self.mk(ExprKind::Quantity { value: 0.0, unit }, span);
                }
                Some(unit) if value.is_finite() => {
                    return self.mk(ExprKind::Quantity { value, unit }, span)
                }
                Some(_) => self
                    .diags
                    .push(too_large("quantity").with_help("write the quantity in a larger unit")),
                None => self.diags.push(
                    Diagnostic::error(
                        "E0103",
                        format!("unknown unit suffix `{}`", suffix.as_str()),
                        ssp,
                        "not a unit",
                    )
                    .with_help(unit_help(suffix.as_str())),
                ),
            }
            return self.mk(ExprKind::Real(0.0), span);
        }
        if frac.is_some() {
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => self.mk(ExprKind::Real(v), span),
                _ => {
                    self.diags
                        .push(too_large("real").with_help("real numbers must be finite"));
                    self.mk(ExprKind::Real(0.0), span)
                }
            }
        } else {
            match text.parse::<i64>() {
                Ok(v) => self.mk(ExprKind::Int(v), span),
                Err(_) => {
                    self.diags.push(
                        too_large("integer")
                            .with_help(format!("integers are at most {} (64-bit)", i64::MAX)),
                    );
                    self.mk(ExprKind::Int(0), span)
                }
            }
        }
    }
}

fn unit_help(suffix: &str) -> String {
    let guess = match suffix {
        "sec" | "secs" | "second" | "seconds" => Some("s"),
        "msec" | "msecs" => Some("ms"),
        "mins" | "minute" | "minutes" => Some("min"),
        "hr" | "hrs" | "hour" | "hours" => Some("h"),
        "degree" | "degrees" | "degs" => Some("deg"),
        "radian" | "radians" | "rads" => Some("rad"),
        "meter" | "meters" | "metre" | "metres" => Some("m"),
        _ => None,
    };
    let all: Vec<&str> = Unit::ALL.iter().map(|u| u.as_str()).collect();
    let all = all.join(" ");
    match guess {
        Some(g) => format!("units are {all}: did you mean `{g}`?"),
        None => format!("units are {all} (written right after the number, as in `200ms`)"),
    }
}

fn repeated_clause(what: &str, at: Span, first: Span) -> Diagnostic {
    Diagnostic::error(
        "E0109",
        format!("a behavior has at most one {what} clause"),
        at,
        format!("second {what}"),
    )
    .with_label(first, "first given here")
    .with_help(match what {
        "trigger" => "combine the conditions in one `when` with `and` / `or`".to_string(),
        "preserves" => "list every device in one `preserves a, b`".to_string(),
        _ => format!("keep one {what}"),
    })
}

fn binop(s: &str) -> BinOp {
    match s {
        "or" => BinOp::Or,
        "and" => BinOp::And,
        "==" => BinOp::Eq,
        "!=" => BinOp::Ne,
        "<" => BinOp::Lt,
        "<=" => BinOp::Le,
        ">" => BinOp::Gt,
        ">=" => BinOp::Ge,
        "+" => BinOp::Add,
        "-" => BinOp::Sub,
        "*" => BinOp::Mul,
        _ => BinOp::Div,
    }
}

fn assemble_behavior(head: BehaviorHead, body: Block) -> Behavior {
    let span = head.span.to(body.span);
    Behavior {
        name: head.name,
        priority: head.priority,
        priority_span: head.priority_span,
        trigger: head.trigger,
        deadline: head.deadline,
        preserves: head.preserves,
        body,
        span,
    }
}

// -----------------------------------------------------------------------------------------
// Turning a pest error into an E01xx diagnostic.

fn describe(r: &str) -> Option<&'static str> {
    Some(match r {
        "ident" | "word" | "named_type" => "a name",
        "expr" | "and_expr" | "cmp_expr" | "add_expr" | "mul_expr" | "unary" | "postfix"
        | "number" | "name" | "paren_or_tuple" | "color" | "kw_true" | "kw_false" | "kw_none"
        | "op_unary" | "kw_not" | "neg" | "digits" => "an expression",
        "op_or" | "op_and" | "op_cmp" | "op_add" | "op_mul" | "kw_or" | "kw_and" => "an operator",
        "method_suffix" | "field_suffix" => "`.`",
        "type_expr" | "option_type" | "stack_type" | "kw_option" | "kw_stack" => "a type",
        "capacity" => "a stack capacity (a whole number)",
        "priority" => "a priority number",
        "string" => "a string",
        "let_stmt" | "if_let" | "if_stmt" | "loop_stmt" | "repeat_stmt" | "lock_stmt"
        | "goto_stmt" | "wait_until" | "wait_stmt" | "assign" | "expr_stmt" | "kw_let"
        | "kw_if" | "kw_loop" | "kw_repeat" | "kw_lock" | "kw_goto" | "kw_wait" => "a statement",
        "trigger" | "when_trigger" | "every_trigger" | "after_trigger" | "kw_always"
        | "kw_when" | "kw_every" | "kw_after" => "a trigger (`when`, `every`, `after` or `always`)",
        "deadline" | "kw_deadline" => "`deadline`",
        "preserves" | "kw_preserves" => "`preserves`",
        "sensor" | "actuator" | "device" | "param" | "op" | "kw_sensor" | "kw_actuator"
        | "kw_device" | "kw_param" | "kw_op" => "a member",
        "var" | "resource" | "state" | "state_head" | "kw_var" | "kw_resource" | "kw_state"
        | "kw_initial" => "a member",
        "behavior" | "behavior_head" | "kw_behavior" => "a behavior",
        "import" | "platform" | "program" | "platform_head" | "program_head" | "kw_import"
        | "kw_platform" | "kw_program" => "an item (`import`, `platform` or `program`)",
        "protocol" | "kw_inherit" | "kw_ceiling" => {
            "a lock protocol (`none`, `inherit` or `ceiling`)"
        }
        "kw_on" => "`on`",
        "kw_priority" => "`priority`",
        "kw_stateful" => "`stateful`",
        "kw_restore" => "`restore`",
        "kw_uses" => "`uses`",
        "kw_takes" => "`takes`",
        "kw_atomic" => "`atomic`",
        "kw_else" => "`else`",
        "kw_until" => "`until`",
        "kw_for" => "`for`",
        "op_ret" => "`->`",
        "op_uses" => "`uses`",
        "op_takes" => "`takes`",
        "block" => "`{`",
        "formals" | "args" => "`(`",
        "formal" => "a parameter",
        "ident_list" => "a name",
        "assign_op" => "`=`",
        _ => return None,
    })
}

/// The token at or after byte `pos`, and how to name it in a message.
fn found_at(lexed: &Lexed, src: &str, file: FileId, pos: usize) -> (Span, String, Option<String>) {
    let tok: Option<&Tok> = lexed.toks.iter().find(|t| t.end > pos);
    match tok {
        None => (
            Span::new(file, src.len(), src.len()),
            "end of file".to_string(),
            None,
        ),
        Some(t) => {
            let text = src.get(t.start..t.end).unwrap_or("");
            let shown: String = text.chars().take(24).collect();
            let desc = match t.kind {
                TokKind::Word if is_keyword(text) => format!("keyword `{shown}`"),
                TokKind::Str => "a string".to_string(),
                _ => format!("`{shown}`"),
            };
            let kw = (t.kind == TokKind::Word && is_keyword(text)).then(|| text.to_string());
            (Span::new(file, t.start, t.end), desc, kw)
        }
    }
}

/// The last token that ends at or before `pos`.
fn token_before<'l>(lexed: &'l Lexed, src: &'l str, pos: usize) -> Option<&'l str> {
    lexed
        .toks
        .iter()
        .rev()
        .find(|t| t.end <= pos)
        .and_then(|t| src.get(t.start..t.end))
}

fn error_diag(
    e: &pest::error::Error<Rule>,
    src: &str,
    file: FileId,
    lexed: &Lexed,
    base: usize,
) -> Diagnostic {
    let pos = base
        + match e.location {
            pest::error::InputLocation::Pos(p) => p,
            pest::error::InputLocation::Span((s, _)) => s,
        };
    let mut expected: Vec<String> = Vec::new();
    let mut push = |s: String| {
        if !expected.contains(&s) {
            expected.push(s);
        }
    };
    let mut at_loc: Vec<String> = Vec::new();
    if let pest::error::ErrorVariant::ParsingError { positives, .. } = &e.variant {
        for r in positives {
            if let Some(d) = describe(&format!("{r:?}")) {
                if !at_loc.iter().any(|x| x == d) {
                    at_loc.push(d.to_string());
                }
            }
        }
    }
    // Checks that only make sense where pest's rule attempts stopped.
    {
        let (span, found, found_kw) = found_at(lexed, src, file, pos);
        let only = |s: &str| at_loc.len() == 1 && at_loc[0] == s;
        if only("a priority number") {
            return Diagnostic::error(
                "E0101",
                "expected a priority number after `priority`",
                span,
                format!("found {found}"),
            )
            .with_help("write a whole number, as in `priority 3`; the higher number wins");
        }
        if let Some(kw) = found_kw {
            if only("a name") {
                return Diagnostic::error(
                    "E0104",
                    format!("`{kw}` is a reserved word and cannot be used as a name"),
                    span,
                    "reserved word",
                )
                .with_help(format!("choose another name, such as `{kw}_` or `my_{kw}`"));
            }
        }
    }
    let attempts = e.parse_attempts();
    let loc = pos;
    let att_pos = attempts.as_ref().map(|a| base + a.max_position);
    let pos = att_pos.map_or(loc, |p| p.max(loc));
    if loc == pos {
        for d in at_loc {
            push(d);
        }
    }
    if let Some(att) = attempts.filter(|_| att_pos == Some(pos)) {
        for cs in att.call_stacks() {
            // `Rule(name)` names the rule that failed; a bare token is listed below. A rule
            // that stands for a whole construct says less than the token it was missing.
            let shown = format!("{:?}", cs.deepest);
            if let Some(name) = shown
                .strip_prefix("Rule(")
                .and_then(|x| x.strip_suffix(')'))
            {
                if let Some(d) = describe(name) {
                    if loc == pos
                        || !matches!(d, "a member" | "a statement" | "a behavior")
                            && !d.starts_with("an item")
                    {
                        push(d.to_string());
                    }
                }
            }
        }
        for t in att.expected_tokens() {
            let token = t.to_string();
            let trimmed = token.trim();
            let skip = trimmed.is_empty()
                || trimmed == "BUILTIN_RULE"
                || (trimmed.len() == 4 && trimmed.contains(".."))
                || trimmed.starts_with("//")
                || trimmed.starts_with("/*")
                || trimmed == ".."
                || trimmed == "\""
                || trimmed == "_"
                || trimmed.chars().all(|c| c.is_ascii_alphabetic());
            if !skip {
                push(format!("`{trimmed}`"));
            }
        }
    }
    // The tokens an expression may start with are already said by "an expression".
    if expected.iter().any(|s| s == "an expression") {
        expected.retain(|s| !matches!(s.as_str(), "`#`" | "`(`" | "`-`"));
    }
    if expected.iter().any(|s| s.starts_with("a lock protocol")) {
        expected.retain(|s| s != "an expression");
    }
    // Operators are always possible after an operand; name them only when nothing else fits.
    if expected.len() > 1 {
        expected.retain(|s| s != "an operator" && s != "`.`");
    }
    let (span, found, _) = found_at(lexed, src, file, pos);
    let before = token_before(lexed, src, pos).unwrap_or("");
    let message = match expected.len() {
        0 => format!("unexpected {found}"),
        _ => format!("expected {}, found {found}", join_or(&expected)),
    };
    let label = if expected.is_empty() {
        "unexpected here".to_string()
    } else {
        format!("expected {}", join_or(&expected))
    };
    let here = src.get(span.range()).unwrap_or("");
    if here == "=" && expected.iter().any(|s| s == "`==`") {
        // `when x = 3`, `if x = 3`: an assignment where only an expression can continue.
        return Diagnostic::error("E0101", message, span, label)
            .with_help("to compare, write `==`")
            .with_suggestion(span, "==", Applicability::MachineApplicable);
    }
    let help = if ["<", "<=", ">", ">=", "==", "!="].contains(&here) && expected.is_empty() {
        "comparisons do not chain: write `a < b and b < c`".to_string()
    } else if before == "priority" {
        "write a whole number, as in `priority 3`".to_string()
    } else if expected.iter().any(|s| s == "a member") {
        "each member starts with its keyword, one per line".to_string()
    } else if expected.iter().any(|s| s == "a statement") {
        "a block holds statements, one per line, and ends with `}`".to_string()
    } else if expected.is_empty() {
        "remove it, or put it on a line of its own if it starts a new statement".to_string()
    } else {
        format!("write {} here", expected[0])
    };
    Diagnostic::error("E0101", message, span, label).with_help(help)
}

fn join_or(xs: &[String]) -> String {
    match xs {
        [] => String::new(),
        [a] => a.clone(),
        [rest @ .., last] => format!("{} or {last}", rest.join(", ")),
    }
}

// -----------------------------------------------------------------------------------------
// Error recovery: parse piece by piece.

#[derive(Clone, Copy, PartialEq, Eq)]
enum Ctx {
    Items,
    Platform,
    Program,
    State,
    Block,
}

struct Recovery<'a> {
    src: &'a str,
    file: FileId,
    lexed: &'a Lexed,
    next_id: &'a mut u32,
    diags: Vec<Diagnostic>,
}

const STMT_KEYWORDS: &[&str] = &["let", "if", "loop", "repeat", "lock", "goto", "wait"];

impl Recovery<'_> {
    fn text(&self, t: &Tok) -> &str {
        self.src.get(t.start..t.end).unwrap_or("")
    }

    /// Indices of the tokens in `[lo, hi)` at bracket depth `depth`.
    fn level(&self, lo: usize, hi: usize, depth: usize) -> Vec<usize> {
        (0..self.lexed.toks.len())
            .filter(|&k| {
                let t = &self.lexed.toks[k];
                t.start >= lo && t.start < hi && t.depth == depth
            })
            .collect()
    }

    fn starts_piece(&self, ctx: Ctx, k: usize, prev: Option<usize>) -> bool {
        let t = &self.lexed.toks[k];
        let w = self.text(t);
        let prev_text = prev.map(|p| self.text(&self.lexed.toks[p])).unwrap_or("");
        if t.kind != TokKind::Word {
            return false;
        }
        match ctx {
            Ctx::Items => matches!(w, "import" | "platform" | "program"),
            Ctx::Platform => matches!(w, "sensor" | "actuator" | "device" | "param" | "op"),
            Ctx::Program => {
                matches!(w, "param" | "var" | "resource" | "initial")
                    || (w == "state" && prev_text != "initial")
            }
            Ctx::State => w == "behavior",
            Ctx::Block => {
                let kw_start = STMT_KEYWORDS.contains(&w);
                if !kw_start && (is_keyword(w) || !t.line_first) {
                    return false;
                }
                // A statement keyword, or a name first on its line, starts a statement unless
                // what precedes left something open (an operator, a comma, a keyword wanting
                // an operand, as `let` before `loop` in `let loop = 1`).
                match prev.map(|p| &self.lexed.toks[p]) {
                    None => true,
                    Some(p) => match p.kind {
                        TokKind::Punct | TokKind::Open(_) => false,
                        TokKind::Word => {
                            let pt = self.text(p);
                            !is_keyword(pt) || matches!(pt, "true" | "false" | "none")
                        }
                        _ => true,
                    },
                }
            }
        }
    }

    /// Cut `[lo, hi)` (the inside of a container at `depth`) into pieces.
    fn pieces(&self, ctx: Ctx, lo: usize, hi: usize, depth: usize) -> Vec<(usize, usize)> {
        let lvl = self.level(lo, hi, depth);
        let mut starts = Vec::new();
        let mut prev = None;
        for &k in &lvl {
            if self.starts_piece(ctx, k, prev) {
                starts.push(self.lexed.toks[k].start);
            }
            prev = Some(k);
        }
        // Anything before the first piece is a piece of its own (and will fail to parse).
        let first_tok = self
            .lexed
            .toks
            .iter()
            .find(|t| t.start >= lo && t.start < hi)
            .map(|t| t.start);
        if let Some(f) = first_tok {
            if starts.first() != Some(&f) {
                starts.insert(0, f);
            }
        }
        let mut out = Vec::new();
        for (i, &s) in starts.iter().enumerate() {
            let e = starts.get(i + 1).copied().unwrap_or(hi);
            out.push((s, e));
        }
        out
    }

    /// A lexical error already covers this piece: its own parse error would repeat it.
    fn covered(&self, a: usize, b: usize) -> bool {
        self.lexed.diags.iter().any(|d| {
            std::iter::once(&d.primary)
                .chain(d.secondary.iter())
                .any(|l| (l.span.start as usize) >= a && (l.span.start as usize) <= b)
        })
    }

    fn leaf_error(&mut self, e: &pest::error::Error<Rule>, a: usize, b: usize) {
        if self.covered(a, b) {
            return;
        }
        let d = error_diag(e, self.src, self.file, self.lexed, a);
        self.diags.push(d);
    }

    /// The first `{` at `depth` in `[a, b)`: (its start, contents end, after its closer).
    fn brace(&self, a: usize, b: usize, depth: usize) -> Option<(usize, usize, usize)> {
        self.lexed
            .toks
            .iter()
            .find(|t| {
                t.start >= a && t.start < b && t.depth == depth && t.kind == TokKind::Open(b'{')
            })
            .and_then(|t| t.close.map(|(ce, after)| (t.start, ce, after)))
    }

    fn trailing(&mut self, after: usize, b: usize, what: &str) {
        let stray = self
            .lexed
            .toks
            .iter()
            .find(|t| t.start >= after && t.start < b)
            .map(|t| (t.start, t.end));
        if let Some((s, e)) = stray {
            if self.covered(s, b) {
                return;
            }
            let text = self.src.get(s..e).unwrap_or("");
            self.diags.push(
                Diagnostic::error(
                    "E0101",
                    format!("unexpected `{text}` after the end of this {what}"),
                    Span::new(self.file, s, e),
                    "unexpected here",
                )
                .with_help("remove it, or move it inside the braces"),
            );
        }
    }

    fn items(&mut self, lo: usize, hi: usize) -> Vec<Item> {
        let mut out = Vec::new();
        for (a, b) in self.pieces(Ctx::Items, lo, hi, 0) {
            let src = self.src;
            let text = src.get(a..b).unwrap_or("");
            match MblParser::parse(Rule::item_only, text) {
                Ok(pairs) => {
                    let mut bl = Builder::new(self.file, a, &mut *self.next_id);
                    for p in pairs.flatten().take(2) {
                        if matches!(p.as_rule(), Rule::import | Rule::platform | Rule::program) {
                            if let Some(it) = bl.item(p) {
                                out.push(it);
                            }
                            break;
                        }
                    }
                    self.diags.append(&mut bl.diags);
                }
                Err(e) => {
                    let w = self
                        .lexed
                        .toks
                        .iter()
                        .find(|t| t.start == a)
                        .map(|t| self.text(t).to_string())
                        .unwrap_or_default();
                    let ctx = match w.as_str() {
                        "platform" => Some(Ctx::Platform),
                        "program" => Some(Ctx::Program),
                        _ => None,
                    };
                    match (ctx, self.brace(a, b, 0)) {
                        (Some(ctx), Some(br)) => {
                            if let Some(it) = self.container_item(ctx, a, b, br) {
                                out.push(it);
                            }
                        }
                        _ => self.leaf_error(&e, a, b),
                    }
                }
            }
        }
        out
    }

    /// Parse `rule` over `[a, b)`, then build with `f` from the rule's one inner pair.
    fn parse_with<T>(
        &mut self,
        rule: Rule,
        a: usize,
        b: usize,
        f: impl FnOnce(&mut Builder<'_>, Pair<'_, Rule>) -> Option<T>,
    ) -> Result<Option<T>, pest::error::Error<Rule>> {
        let src = self.src;
        let text = src.get(a..b).unwrap_or("");
        let mut pairs = MblParser::parse(rule, text)?;
        let inner = pairs.next().and_then(|p| p.into_inner().next());
        let mut bl = Builder::new(self.file, a, &mut *self.next_id);
        let r = inner.and_then(|p| f(&mut bl, p));
        self.diags.append(&mut bl.diags);
        Ok(r)
    }

    fn container_item(
        &mut self,
        ctx: Ctx,
        a: usize,
        b: usize,
        br: (usize, usize, usize),
    ) -> Option<Item> {
        let (open, close, after) = br;
        let span = Span::new(self.file, a, after);
        self.trailing(after, b, "item");
        if ctx == Ctx::Platform {
            let head = self.parse_with(Rule::platform_head_only, a, open, |bl, p| {
                Some(bl.platform_head(p))
            });
            let members = self.platform_members(open + 1, close, 1);
            match head {
                Ok(Some(name)) => Some(Item::Platform(Platform {
                    name,
                    members,
                    span,
                })),
                Ok(None) => None,
                Err(e) => {
                    self.leaf_error(&e, a, open);
                    None
                }
            }
        } else {
            let head = self.parse_with(Rule::program_head_only, a, open, |bl, p| {
                Some(bl.program_head(p))
            });
            let members = self.program_members(open + 1, close, 1);
            match head {
                Ok(Some((name, platform))) => Some(Item::Program(Program {
                    name,
                    platform,
                    members,
                    span,
                })),
                Ok(None) => None,
                Err(e) => {
                    self.leaf_error(&e, a, open);
                    None
                }
            }
        }
    }

    fn platform_members(&mut self, lo: usize, hi: usize, depth: usize) -> Vec<PlatformMember> {
        let mut out = Vec::new();
        for (a, b) in self.pieces(Ctx::Platform, lo, hi, depth) {
            match self.parse_with(Rule::platform_member_only, a, b, |bl, p| {
                bl.platform_member(p)
            }) {
                Ok(Some(m)) => out.push(m),
                Ok(None) => {}
                Err(e) => self.leaf_error(&e, a, b),
            }
        }
        out
    }

    fn program_members(&mut self, lo: usize, hi: usize, depth: usize) -> Vec<ProgramMember> {
        let mut out = Vec::new();
        for (a, b) in self.pieces(Ctx::Program, lo, hi, depth) {
            match self.parse_with(Rule::program_member_only, a, b, |bl, p| {
                bl.program_member(p)
            }) {
                Ok(Some(m)) => out.push(m),
                Ok(None) => {}
                Err(e) => {
                    let is_state = self
                        .level(a, b, depth)
                        .iter()
                        .take(2)
                        .any(|&k| self.text(&self.lexed.toks[k]) == "state");
                    match self.brace(a, b, depth) {
                        Some(br) if is_state => {
                            if let Some(s) = self.recover_state(a, b, depth, br) {
                                out.push(ProgramMember::State(s));
                            }
                        }
                        _ => self.leaf_error(&e, a, b),
                    }
                }
            }
        }
        out
    }

    fn recover_state(
        &mut self,
        a: usize,
        b: usize,
        depth: usize,
        br: (usize, usize, usize),
    ) -> Option<StateDecl> {
        let (open, close, after) = br;
        self.trailing(after, b, "state");
        let head = self.parse_with(Rule::state_head_only, a, open, |bl, p| {
            Some(bl.state_head(p))
        });
        let mut behaviors = Vec::new();
        for (pa, pb) in self.pieces(Ctx::State, open + 1, close, depth + 1) {
            match self.parse_with(Rule::behavior_only, pa, pb, |bl, p| Some(bl.behavior(p))) {
                Ok(Some(bh)) => behaviors.push(bh),
                Ok(None) => {}
                Err(e) => match self.brace(pa, pb, depth + 1) {
                    Some(bbr) => {
                        if let Some(bh) = self.recover_behavior(pa, pb, depth + 1, bbr) {
                            behaviors.push(bh);
                        }
                    }
                    None => self.leaf_error(&e, pa, pb),
                },
            }
        }
        match head {
            Ok(Some((initial, name))) => Some(StateDecl {
                name,
                initial,
                behaviors,
                span: Span::new(self.file, a, after),
            }),
            Ok(None) => None,
            Err(e) => {
                self.leaf_error(&e, a, open);
                None
            }
        }
    }

    fn recover_behavior(
        &mut self,
        a: usize,
        b: usize,
        depth: usize,
        br: (usize, usize, usize),
    ) -> Option<Behavior> {
        let (open, close, after) = br;
        self.trailing(after, b, "behavior");
        let head = self.parse_with(Rule::behavior_head_only, a, open, |bl, p| {
            Some(bl.behavior_head(p))
        });
        let mut stmts = Vec::new();
        for (sa, sb) in self.pieces(Ctx::Block, open + 1, close, depth + 1) {
            match self.parse_with(Rule::stmt_only, sa, sb, |bl, p| bl.stmt(p)) {
                Ok(Some(s)) => stmts.push(s),
                Ok(None) => {}
                Err(e) => self.leaf_error(&e, sa, sb),
            }
        }
        let body = Block {
            stmts,
            span: Span::new(self.file, open, after),
        };
        match head {
            Ok(Some(h)) => Some(assemble_behavior(h, body)),
            Ok(None) => None,
            Err(e) => {
                self.leaf_error(&e, a, open);
                None
            }
        }
    }
}
