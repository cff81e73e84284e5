//! Rule T-23: a duration or count written with literals only is checked for its value. Lowering
//! turns durations into whole milliseconds (0 to 2³²−1) and counts into repetitions, so a
//! negative, non-finite or too large literal value would otherwise be clamped silently (a
//! negative `takes` becoming 0 ms would make the hazard analysis unsound).
//!
//! Only literals, parentheses, unary minus and `+ - * /` are evaluated, with the run-time
//! semantics of `crate::sem` (so a count that wraps is checked as the `i32` it wraps to); an expression with a
//! name (a param) is checked where its value is known (lowering, with `--set`).

use super::checker::Checker;
use crate::codes::Code;
use crate::diag::Diagnostic;
use crate::sem;
use crate::syntax::ast::{self, BinOp, ExprKind, UnOp};

/// The largest duration lowering can hold: 2³²−1 ms (about 49.7 days).
pub const MAX_DURATION_MS: f64 = u32::MAX as f64;

/// The run-time value of an expression of literals, computed with the one value semantics
/// (`crate::sem`, rule D-arith: `i32` wrapping, `f32`, division by zero gives 0), so that what
/// the checker accepts is what lowering, the interpreter and the firmware will compute.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Lit {
    Int(i32),
    Real(f32),
}

impl Lit {
    fn real(self) -> f32 {
        match self {
            Lit::Int(i) => sem::widen(i),
            Lit::Real(x) => x,
        }
    }
}

/// What [`literal_value`] found: the value, and whether some division had a zero divisor
/// (D-arith makes it 0, which is never what a duration or count written so meant).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LitValue {
    pub value: Lit,
    pub divides_by_zero: bool,
}

/// The value (durations in seconds) of an expression of literals, or `None` when it uses a
/// name, a call or anything else not known here.
pub fn literal_value(e: &ast::Expr) -> Option<LitValue> {
    let mut dz = false;
    let value = lit(e, &mut dz)?;
    Some(LitValue {
        value,
        divides_by_zero: dz,
    })
}

fn lit(e: &ast::Expr, dz: &mut bool) -> Option<Lit> {
    match &e.kind {
        // As lowering turns literals into IR constants.
        ExprKind::Int(v) => Some(Lit::Int(*v as i32)),
        ExprKind::Real(v) => Some(Lit::Real(*v as f32)),
        ExprKind::Quantity { value, unit } => Some(Lit::Real((value * unit.to_si()) as f32)),
        ExprKind::Paren(inner) => lit(inner, dz),
        ExprKind::Unary {
            op: UnOp::Neg,
            operand,
        } => Some(match lit(operand, dz)? {
            Lit::Int(i) => Lit::Int(sem::i_neg(i)),
            Lit::Real(x) => Lit::Real(sem::f_neg(x)),
        }),
        ExprKind::Binary { op, lhs, rhs } => {
            let (a, b) = (lit(lhs, dz)?, lit(rhs, dz)?);
            if *op == BinOp::Div && b.real() == 0.0 {
                *dz = true;
            }
            Some(match (a, b) {
                (Lit::Int(x), Lit::Int(y)) => Lit::Int(match op {
                    BinOp::Add => sem::i_add(x, y),
                    BinOp::Sub => sem::i_sub(x, y),
                    BinOp::Mul => sem::i_mul(x, y),
                    BinOp::Div => sem::i_div(x, y),
                    _ => return None,
                }),
                _ => {
                    let (x, y) = (a.real(), b.real());
                    Lit::Real(match op {
                        BinOp::Add => sem::f_add(x, y),
                        BinOp::Sub => sem::f_sub(x, y),
                        BinOp::Mul => sem::f_mul(x, y),
                        BinOp::Div => sem::f_div(x, y),
                        _ => return None,
                    })
                }
            })
        }
        _ => None,
    }
}

impl Checker<'_, '_> {
    /// E0226 when a literal duration (`what`: "a `wait`", "a `deadline`") is negative, not
    /// finite, or above [`MAX_DURATION_MS`].
    pub fn check_duration_value(&mut self, e: &ast::Expr, what: &str) {
        let Some(LitValue {
            value,
            divides_by_zero,
        }) = literal_value(e)
        else {
            return;
        };
        let ms = f64::from(value.real()) * 1000.0;
        let problem = if divides_by_zero {
            Some("divides by zero (which gives 0, D-arith)".to_string())
        } else if !ms.is_finite() {
            Some("is not a finite duration".to_string())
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
            self.e0226(
                e,
                format!("{what} must be a duration from 0 to {}ms", u32::MAX),
                p,
                "write a duration of zero or more, e.g. `2s` or `500ms`",
            );
        }
    }

    /// E0226 when a literal `repeat` count is negative, not finite, or above `i32::MAX`.
    pub fn check_count_value(&mut self, e: &ast::Expr, what: &str) {
        let Some(LitValue {
            value,
            divides_by_zero,
        }) = literal_value(e)
        else {
            return;
        };
        // A count is the `i32` the runtime computes (D-arith wraps), not the exact sum.
        let v = match value {
            Lit::Int(i) => f64::from(i),
            Lit::Real(x) => f64::from(x),
        };
        let problem = if divides_by_zero {
            Some("divides by zero (which gives 0, D-arith)".to_string())
        } else if !v.is_finite() {
            Some("is not a finite number".to_string())
        } else if v < 0.0 {
            Some(format!("is negative ({})", fmt_num(v)))
        } else if v > f64::from(i32::MAX) {
            // The run-time counter is an `i32` (H-time's `repeat_count`, D-arith).
            Some(format!("is above {}", i32::MAX))
        } else {
            None
        };
        if let Some(p) = problem {
            self.e0226(
                e,
                format!("{what} must be a count from 0 to {}", i32::MAX),
                p,
                "write a count of zero or more, e.g. `repeat 3 { ... }`",
            );
        }
    }

    fn e0226(&mut self, e: &ast::Expr, message: String, problem: String, help: &str) {
        self.emit(
            Diagnostic::error(Code::E0226, message, e.span, format!("this {problem}"))
                .with_help(help),
        );
    }
}

fn fmt_num(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v}")
    }
}
