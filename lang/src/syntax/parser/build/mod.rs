//! Building the AST from pest pairs: items, platform and program members, states, behaviors
//! and their clauses, and types. Statements are in [`stmt`], expressions in [`expr`]. The
//! builder reports what the grammar accepts but MBL refuses (repeated clauses, numbers out of
//! range, nesting too deep).

mod expr;
mod stmt;

use super::Rule;
use crate::diag::{Code, Diagnostic};
use crate::source::{FileId, Span};
use crate::syntax::ast::*;
use pest::iterators::Pair;

pub(crate) struct Builder<'a> {
    file: FileId,
    /// Offset of the parsed piece in the file (recovery parses pieces on their own).
    base: usize,
    next_id: &'a mut u32,
    pub(crate) diags: Vec<Diagnostic>,
    /// Current expression nesting, against [`MAX_EXPR_DEPTH`].
    depth: usize,
    too_deep: bool,
}

pub(crate) struct BehaviorHead {
    name: Ident,
    priority: u32,
    priority_span: Span,
    trigger: Option<Trigger>,
    deadline: Option<Expr>,
    preserves: Vec<Ident>,
    span: Span,
}

pub(crate) fn kids(p: Pair<'_, Rule>) -> Vec<Pair<'_, Rule>> {
    p.into_inner().collect()
}

pub(crate) fn has(ps: &[Pair<'_, Rule>], r: Rule) -> bool {
    ps.iter().any(|p| p.as_rule() == r)
}

pub(crate) fn first<'i>(ps: &[Pair<'i, Rule>], r: Rule) -> Option<Pair<'i, Rule>> {
    ps.iter().find(|p| p.as_rule() == r).cloned()
}

pub(crate) fn all<'i>(ps: &[Pair<'i, Rule>], r: Rule) -> Vec<Pair<'i, Rule>> {
    ps.iter().filter(|p| p.as_rule() == r).cloned().collect()
}

impl<'a> Builder<'a> {
    pub(crate) fn new(file: FileId, base: usize, next_id: &'a mut u32) -> Self {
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
    pub(crate) fn span(&self, p: &Pair<'_, Rule>) -> Span {
        let s = p.as_span();
        let trailing = s.as_str().len() - s.as_str().trim_end().len();
        let end = (s.end() - trailing).max(s.start());
        Span::new(self.file, self.base + s.start(), self.base + end)
    }

    pub(crate) fn id(&mut self) -> ExprId {
        let id = ExprId(*self.next_id);
        *self.next_id = self.next_id.wrapping_add(1);
        id
    }

    pub(crate) fn mk(&mut self, kind: ExprKind, span: Span) -> Expr {
        Expr {
            id: self.id(),
            kind,
            span,
        }
    }

    /// Placeholder for a piece the grammar guarantees; never reached on a successful parse.
    pub(crate) fn missing_ident(&self, at: Span) -> Ident {
        Ident {
            name: String::new(),
            span: at,
        }
    }

    pub(crate) fn ident(&self, p: &Pair<'_, Rule>) -> Ident {
        Ident {
            name: p.as_str().to_string(),
            span: self.span(p),
        }
    }

    pub(crate) fn nth_ident(&self, ps: &[Pair<'_, Rule>], n: usize, at: Span) -> Ident {
        all(ps, Rule::ident)
            .get(n)
            .map(|p| self.ident(p))
            .unwrap_or_else(|| self.missing_ident(at))
    }

    pub(crate) fn opt_expr(&mut self, p: Option<Pair<'_, Rule>>) -> Option<Expr> {
        p.map(|p| self.expr(p))
    }

    pub(crate) fn expr_or_dummy(&mut self, p: Option<Pair<'_, Rule>>, at: Span) -> Expr {
        match p {
            Some(p) => self.expr(p),
            None => self.mk(ExprKind::Int(0), at),
        }
    }

    pub(crate) fn item(&mut self, p: Pair<'_, Rule>) -> Option<Item> {
        match p.as_rule() {
            Rule::import => Some(Item::Import(self.import(p))),
            Rule::platform => self.platform(p).map(Item::Platform),
            Rule::program => self.program(p).map(Item::Program),
            _ => None,
        }
    }

    pub(crate) fn import(&mut self, p: Pair<'_, Rule>) -> Import {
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

    pub(crate) fn platform_head(&mut self, p: Pair<'_, Rule>) -> Ident {
        let at = self.span(&p);
        self.nth_ident(&kids(p), 0, at)
    }

    pub(crate) fn platform(&mut self, p: Pair<'_, Rule>) -> Option<Platform> {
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

    pub(crate) fn platform_member(&mut self, p: Pair<'_, Rule>) -> Option<PlatformMember> {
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

    pub(crate) fn param(&mut self, ps: &[Pair<'_, Rule>], span: Span) -> ParamDecl {
        ParamDecl {
            name: self.nth_ident(ps, 0, span),
            ty: self.type_or_dummy(first(ps, Rule::type_expr), span),
            default: self.expr_or_dummy(first(ps, Rule::expr), span),
            span,
        }
    }

    pub(crate) fn formals(&mut self, p: Option<Pair<'_, Rule>>) -> Vec<FormalParam> {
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

    pub(crate) fn ident_list(&mut self, p: Pair<'_, Rule>) -> Vec<Ident> {
        kids(p)
            .iter()
            .filter(|i| i.as_rule() == Rule::ident)
            .map(|i| self.ident(i))
            .collect()
    }

    pub(crate) fn program_head(&mut self, p: Pair<'_, Rule>) -> (Ident, Ident) {
        let at = self.span(&p);
        let ps = kids(p);
        (self.nth_ident(&ps, 0, at), self.nth_ident(&ps, 1, at))
    }

    pub(crate) fn program(&mut self, p: Pair<'_, Rule>) -> Option<Program> {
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

    pub(crate) fn program_member(&mut self, p: Pair<'_, Rule>) -> Option<ProgramMember> {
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

    pub(crate) fn state_head(&mut self, p: Pair<'_, Rule>) -> (bool, Ident) {
        let at = self.span(&p);
        let ps = kids(p);
        (has(&ps, Rule::kw_initial), self.nth_ident(&ps, 0, at))
    }

    pub(crate) fn state(&mut self, p: Pair<'_, Rule>) -> StateDecl {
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

    pub(crate) fn behavior(&mut self, p: Pair<'_, Rule>) -> Behavior {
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

    pub(crate) fn behavior_head(&mut self, p: Pair<'_, Rule>) -> BehaviorHead {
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
                                Code::E0107,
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

    pub(crate) fn trigger(&mut self, p: Pair<'_, Rule>) -> Trigger {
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

    pub(crate) fn type_or_dummy(&mut self, p: Option<Pair<'_, Rule>>, at: Span) -> TypeExpr {
        match p {
            Some(p) => self.type_expr(p),
            None => TypeExpr {
                kind: TypeExprKind::Named(self.missing_ident(at)),
                span: at,
            },
        }
    }

    pub(crate) fn type_expr(&mut self, p: Pair<'_, Rule>) -> TypeExpr {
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
                                        Code::E0107,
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
}

pub(crate) fn repeated_clause(what: &str, at: Span, first: Span) -> Diagnostic {
    Diagnostic::error(
        Code::E0109,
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

pub(crate) fn assemble_behavior(head: BehaviorHead, body: Block) -> Behavior {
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
