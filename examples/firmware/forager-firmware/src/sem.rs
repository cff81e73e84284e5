//! The meaning of MBL's values (rules D-arith, D-builtin, D-random, D-time of `docs/spec.md`):
//! every operator, comparison and pure builtin on the run-time representations (`int` is
//! `i32`, `real` and quantities are `f32` in SI units), once.
//!
//! Owns: wrapping `i32` arithmetic, `f32` arithmetic with division by zero defined, the
//! comparisons, `abs min max clamp distance bearing`, the map from a unit draw to
//! `random(lo, hi)`, int→real widening and the seconds→milliseconds rounding.
//! Every reader of values calls these functions: the IR evaluator (`ir::eval`, which is both
//! the constant folder and the interpreter's expression engine) and the emitted firmware,
//! into whose crate this file is copied verbatim beside `mathf.rs`. Uses only `core` and
//! `mathf`: keep it that way, or the copies stop compiling.
//!
//! Which function applies is decided statically: lowering gives every IR expression its
//! representation type and makes widening explicit, so no caller ever mixes `i32` and `f32`.
#![allow(dead_code)]

use super::mathf;

// ---- int (i32): wraps; division truncates toward zero; by zero gives 0 ----

pub fn i_add(a: i32, b: i32) -> i32 {
    a.wrapping_add(b)
}
pub fn i_sub(a: i32, b: i32) -> i32 {
    a.wrapping_sub(b)
}
pub fn i_mul(a: i32, b: i32) -> i32 {
    a.wrapping_mul(b)
}
/// `i32::MIN / -1` wraps to `i32::MIN` like every other overflow.
pub fn i_div(a: i32, b: i32) -> i32 {
    if b == 0 {
        0
    } else {
        a.wrapping_div(b)
    }
}
pub fn i_neg(a: i32) -> i32 {
    a.wrapping_neg()
}
/// `abs(i32::MIN) == i32::MIN` (wraps).
pub fn i_abs(a: i32) -> i32 {
    a.wrapping_abs()
}
pub fn i_eq(a: i32, b: i32) -> bool {
    a == b
}
pub fn i_ne(a: i32, b: i32) -> bool {
    a != b
}
pub fn i_lt(a: i32, b: i32) -> bool {
    a < b
}
pub fn i_le(a: i32, b: i32) -> bool {
    a <= b
}
pub fn i_gt(a: i32, b: i32) -> bool {
    a > b
}
pub fn i_ge(a: i32, b: i32) -> bool {
    a >= b
}
/// `min(a, b)`: `b` if `b < a`, else `a`.
pub fn i_min(a: i32, b: i32) -> i32 {
    if b < a {
        b
    } else {
        a
    }
}
/// `max(a, b)`: `b` if `b > a`, else `a`.
pub fn i_max(a: i32, b: i32) -> i32 {
    if b > a {
        b
    } else {
        a
    }
}
/// `clamp(x, lo, hi)`: `lo` if `x < lo`, else `hi` if `x > hi`, else `x`.
pub fn i_clamp(x: i32, lo: i32, hi: i32) -> i32 {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}
/// `random(lo, hi)` on ints from a draw `u` in `[0, 1)`: `lo` when `hi <= lo`, else `lo + k`
/// with `k = (hi - lo) as f32 * u` truncated, at most `hi - lo - 1` (so a draw that rounds up
/// to the span stays inside). Computed in `i64`: the span of two `i32` always fits.
pub fn i_random(lo: i32, hi: i32, u: f32) -> i32 {
    if hi <= lo {
        return lo;
    }
    let span = hi as i64 - lo as i64;
    let k = ((span as f32 * u) as i64).clamp(0, span - 1);
    (lo as i64 + k) as i32
}

// ---- real and quantities (f32, IEEE): division by zero (either sign) gives 0 ----

/// int → real (rule D-11 and mixed arithmetic): the nearest `f32`.
pub fn widen(a: i32) -> f32 {
    a as f32
}
pub fn f_add(a: f32, b: f32) -> f32 {
    a + b
}
pub fn f_sub(a: f32, b: f32) -> f32 {
    a - b
}
pub fn f_mul(a: f32, b: f32) -> f32 {
    a * b
}
pub fn f_div(a: f32, b: f32) -> f32 {
    if b == 0.0 {
        0.0
    } else {
        a / b
    }
}
pub fn f_neg(a: f32) -> f32 {
    -a
}
pub fn f_abs(a: f32) -> f32 {
    mathf::abs(a)
}
/// IEEE comparisons: anything compared with NaN is false, except `!=`.
pub fn f_eq(a: f32, b: f32) -> bool {
    a == b
}
pub fn f_ne(a: f32, b: f32) -> bool {
    a != b
}
pub fn f_lt(a: f32, b: f32) -> bool {
    a < b
}
pub fn f_le(a: f32, b: f32) -> bool {
    a <= b
}
pub fn f_gt(a: f32, b: f32) -> bool {
    a > b
}
pub fn f_ge(a: f32, b: f32) -> bool {
    a >= b
}
/// `min(a, b)`: `b` if `b < a`, else `a` (so `min(NaN, 1) == NaN`, `min(1, NaN) == 1`).
pub fn f_min(a: f32, b: f32) -> f32 {
    if b < a {
        b
    } else {
        a
    }
}
pub fn f_max(a: f32, b: f32) -> f32 {
    if b > a {
        b
    } else {
        a
    }
}
pub fn f_clamp(x: f32, lo: f32, hi: f32) -> f32 {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}
/// `random(lo, hi)` on reals from a draw `u` in `[0, 1)`: `lo + (hi - lo) * u`.
pub fn f_random(lo: f32, hi: f32, u: f32) -> f32 {
    lo + (hi - lo) * u
}

// ---- positions ----

/// `distance(a, b)` between two points.
pub fn distance(ax: f32, ay: f32, bx: f32, by: f32) -> f32 {
    mathf::hypot(bx - ax, by - ay)
}
/// `bearing(from, to)`: the angle to `(tx, ty)` from the pose's heading, in (-pi, pi]
/// (0 when anything is NaN or infinite: `mathf::wrap`).
pub fn bearing(x: f32, y: f32, theta: f32, tx: f32, ty: f32) -> f32 {
    mathf::bearing(x, y, theta, tx, ty)
}

// ---- time ----

/// Seconds (as MBL stores a duration) to whole milliseconds (rule D-time): round half up;
/// negative and NaN give 0; saturating.
pub fn secs_to_ms(s: f32) -> u32 {
    if s.is_nan() || s <= 0.0 {
        0
    } else if s >= 4_294_967.0 {
        u32::MAX
    } else {
        (s * 1000.0 + 0.5) as u32
    }
}
