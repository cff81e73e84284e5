//! Rule T-23: a duration or count written with literals only is checked for its value. Lowering
//! turns durations into whole milliseconds (0 to 2³²−1) and counts into repetitions, so a
//! negative, non-finite or too large literal value would otherwise be clamped silently (a
//! negative `takes` becoming 0 ms would make the hazard analysis unsound).
//!
//! Only literals, parentheses, unary minus and `+ - * /` are evaluated; an expression with a
//! name (a param) is checked where its value is known (lowering, with `--set`).

use super::checker::Checker;
use crate::diag::Diagnostic;
use crate::syntax::ast::{self, BinOp, ExprKind, UnOp};

/// The largest duration lowering can hold: 2³²−1 ms (about 49.7 days).
pub const MAX_DURATION_MS: f64 = u32::MAX as f64;

/// The value (durations in seconds) of an expression of literals, or `None` when it uses a
/// name, a call or anything else not known here.
pub fn literal_value(e: &ast::Expr) -> Option<f64> {
    match &e.kind {
        ExprKind::Int(v) => Some(*v as f64),
        ExprKind::Real(v) => Some(*v),
        ExprKind::Quantity { value, unit } => Some(value * unit.to_si()),
        ExprKind::Paren(inner) => literal_value(inner),
        ExprKind::Unary {
            op: UnOp::Neg,
            operand,
        } => literal_value(operand).map(|v| -v),
        ExprKind::Binary { op, lhs, rhs } => {
            let (a, b) = (literal_value(lhs)?, literal_value(rhs)?);
            match op {
                BinOp::Add => Some(a + b),
                BinOp::Sub => Some(a - b),
                BinOp::Mul => Some(a * b),
                BinOp::Div => Some(a / b),
                _ => None,
            }
        }
        _ => None,
    }
}

impl Checker<'_, '_> {
    /// E0226 when a literal duration (`what`: "a `wait`", "a `deadline`") is negative, not
    /// finite, or above [`MAX_DURATION_MS`].
    pub fn check_duration_value(&mut self, e: &ast::Expr, what: &str) {
        let Some(v) = literal_value(e) else {
            return;
        };
        let ms = v * 1000.0;
        let problem = if !ms.is_finite() {
            Some("is not a finite duration (a division by zero?)".to_string())
        } else if ms < 0.0 {
            Some(format!("is negative ({} ms)", fmt_num(ms)))
        } else if ms > MAX_DURATION_MS {
            Some(format!(
                "is {} ms, above the largest duration, {} ms",
                fmt_num(ms),
                u32::MAX
            ))
        } else {
            None
        };
        if let Some(p) = problem {
            self.emit(
                Diagnostic::error(
                    "E0226",
                    format!("{what} must be a duration from 0 to {}ms", u32::MAX),
                    e.span,
                    format!("this {p}"),
                )
                .with_help("write a duration of zero or more, e.g. `2s` or `500ms`"),
            );
        }
    }

    /// E0226 when a literal `repeat` count is negative or not a whole number.
    pub fn check_count_value(&mut self, e: &ast::Expr, what: &str) {
        let Some(v) = literal_value(e) else {
            return;
        };
        let problem = if !v.is_finite() {
            Some("is not a finite number (a division by zero?)".to_string())
        } else if v < 0.0 {
            Some(format!("is negative ({})", fmt_num(v)))
        } else if v > u32::MAX as f64 {
            Some(format!("is above {}", u32::MAX))
        } else {
            None
        };
        if let Some(p) = problem {
            self.emit(
                Diagnostic::error(
                    "E0226",
                    format!("{what} must be a count from 0 to {}", u32::MAX),
                    e.span,
                    format!("this {p}"),
                )
                .with_help("write a count of zero or more, e.g. `repeat 3 { ... }`"),
            );
        }
    }
}

fn fmt_num(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v}")
    }
}
