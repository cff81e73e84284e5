//! Building statements and blocks.

use super::{all, first, kids, Builder};
use crate::diag::{Code, Diagnostic};
use crate::source::Span;
use crate::syntax::ast::*;
use crate::syntax::parser::Rule;
use pest::iterators::Pair;

impl Builder<'_> {
    pub(crate) fn block(&mut self, p: Pair<'_, Rule>) -> Block {
        let span = self.span(&p);
        let stmts = kids(p).into_iter().filter_map(|s| self.stmt(s)).collect();
        Block { stmts, span }
    }

    pub(crate) fn block_or_empty(&mut self, p: Option<Pair<'_, Rule>>, at: Span) -> Block {
        match p {
            Some(b) => self.block(b),
            None => Block {
                stmts: Vec::new(),
                span: at,
            },
        }
    }

    pub(crate) fn else_part(&mut self, p: Option<Pair<'_, Rule>>) -> Option<Box<Else>> {
        let p = p?;
        let inner = p.into_inner().find(|q| q.as_rule() != Rule::kw_else)?;
        if inner.as_rule() == Rule::block {
            return Some(Box::new(Else::Block(self.block(inner))));
        }
        self.stmt(inner).map(|s| Box::new(Else::If(s)))
    }

    pub(crate) fn stmt(&mut self, p: Pair<'_, Rule>) -> Option<Stmt> {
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
                            Code::E0101,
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
}
