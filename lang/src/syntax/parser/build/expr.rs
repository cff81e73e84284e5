//! Building expressions: operators by precedence, calls, fields and methods, literals with
//! their units, and the nesting limit (E0110).

use super::{first, kids, Builder};
use crate::diag::{Code, Diagnostic};
use crate::source::Span;
use crate::syntax::ast::*;
use crate::syntax::parser::{Rule, MAX_EXPR_DEPTH};
use pest::iterators::Pair;

impl Builder<'_> {
    pub(crate) fn expr(&mut self, p: Pair<'_, Rule>) -> Expr {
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
    pub(crate) fn refuse_deep(&mut self, span: Span) -> Expr {
        if !self.too_deep {
            self.too_deep = true;
            self.diags.push(
                Diagnostic::error(
                    Code::E0110,
                    "expression nested too deeply",
                    span,
                    format!("more than {MAX_EXPR_DEPTH} levels of nesting"),
                )
                .with_help("split the expression with `let` locals"),
            );
        }
        self.mk(ExprKind::Int(0), span)
    }

    pub(crate) fn expr_inner(&mut self, p: Pair<'_, Rule>, span: Span) -> Expr {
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

    pub(crate) fn args(&mut self, p: Option<Pair<'_, Rule>>) -> Vec<Expr> {
        match p {
            Some(p) => kids(p).into_iter().map(|q| self.expr(q)).collect(),
            None => Vec::new(),
        }
    }

    pub(crate) fn number(&mut self, p: Pair<'_, Rule>, span: Span) -> Expr {
        let ps = kids(p);
        let digits = first(&ps, Rule::digits).map(|q| q.as_str()).unwrap_or("0");
        let frac = first(&ps, Rule::fraction).map(|q| q.as_str());
        let text = format!("{digits}{}", frac.unwrap_or(""));
        let too_large = |what: &str| {
            Diagnostic::error(
                Code::E0107,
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
                        Code::E0103,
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

pub(crate) fn unit_help(suffix: &str) -> String {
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

pub(crate) fn binop(s: &str) -> BinOp {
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
