//! Float math shared, byte for byte, by the interpreter and the emitted firmware.
//!
//! `no_std` targets have no `sqrt`, `sin` or `atan2` without a dependency, and the firmware
//! crate may have none; so both consumers use these functions, and the emitter copies this
//! file verbatim into every emitted crate. Same code, same rounding, same trace.
//! Uses only `core` arithmetic: keep it that way.
// `x != x` is the NaN test that needs no method; PI is spelled out so the copy stays self-contained.
#![allow(clippy::approx_constant, clippy::eq_op)]

/// pi as f32.
pub const PI: f32 = core::f32::consts::PI;

pub fn abs(x: f32) -> f32 {
    if x < 0.0 {
        -x
    } else {
        x
    }
}

/// Square root by Newton's method from a bit-level first guess (exact to about 1 ulp).
pub fn sqrt(x: f32) -> f32 {
    if x <= 0.0 || x.is_nan() {
        return 0.0;
    }
    if x == f32::INFINITY {
        // Newton's step would compute inf / inf = NaN.
        return x;
    }
    let mut y = f32::from_bits((x.to_bits() >> 1) + 0x1fbd_1df5);
    let mut i = 0;
    while i < 4 {
        y = 0.5 * (y + x / y);
        i += 1;
    }
    y
}

/// Wrap an angle into (-pi, pi], in bounded time for every input: NaN and +-inf give 0.
///
/// One reduction step subtracts `trunc(a / 2pi) * 2pi`; at most two corrections by 2pi
/// follow. For |a| beyond about 1e4 rad a step leaves a remainder of a few ulps of `a` (the
/// product rounds), so the step repeats, each time on a number about 2^20 smaller: eight
/// steps reach (-pi, pi] from any finite `f32` (|a| <= 3.4e38). The loops are counted so
/// no input can make them run on (an earlier version looped forever above ~1.35e10 rad).
pub fn wrap(a: f32) -> f32 {
    // NaN and +-inf: `a - a` is NaN exactly for those.
    if a - a != 0.0 {
        return 0.0;
    }
    let two_pi = 2.0 * PI;
    let mut a = a;
    let mut steps = 0;
    while (a > PI || a <= -PI) && steps < 8 {
        let q = a / two_pi;
        // trunc(q) without `f32::trunc` (not in core): an f32 of magnitude 2^23 or more is an
        // integer already, and below that it fits an i32.
        let k = if abs(q) < 8_388_608.0 {
            (q as i32) as f32
        } else {
            q
        };
        a -= k * two_pi;
        let mut fix = 0;
        while a > PI && fix < 2 {
            a -= two_pi;
            fix += 1;
        }
        while a <= -PI && fix < 4 {
            a += two_pi;
            fix += 1;
        }
        steps += 1;
    }
    if a > PI || a <= -PI {
        // Unreachable for f32 inputs (see above); kept so the contract holds by construction.
        0.0
    } else {
        a
    }
}

/// atan on [-1, 1] (minimax polynomial, error below 1e-5 rad).
fn atan_unit(z: f32) -> f32 {
    let z2 = z * z;
    z * (0.999_866 + z2 * (-0.330_299_5 + z2 * (0.180_141 + z2 * (-0.085_133 + z2 * 0.020_835_1))))
}

/// Four-quadrant arctangent of y/x, in (-pi, pi]; `atan2(0, 0) == 0`.
pub fn atan2(y: f32, x: f32) -> f32 {
    if x == 0.0 && y == 0.0 {
        return 0.0;
    }
    let ax = abs(x);
    let ay = abs(y);
    let r = if ax >= ay {
        atan_unit(ay / ax)
    } else {
        PI / 2.0 - atan_unit(ax / ay)
    };
    let r = if x < 0.0 { PI - r } else { r };
    if y < 0.0 {
        -r
    } else {
        r
    }
}

/// sine (range-reduced Taylor series, error below 1e-6 on (-pi, pi]).
pub fn sin(a: f32) -> f32 {
    let mut x = wrap(a);
    // fold into [-pi/2, pi/2]
    if x > PI / 2.0 {
        x = PI - x;
    } else if x < -PI / 2.0 {
        x = -PI - x;
    }
    let x2 = x * x;
    x * (1.0
        - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0 * (1.0 - x2 / 110.0)))))
}

pub fn cos(a: f32) -> f32 {
    sin(a + PI / 2.0)
}

/// Distance between two points.
pub fn hypot(dx: f32, dy: f32) -> f32 {
    sqrt(dx * dx + dy * dy)
}

/// Bearing from a pose `(x, y, theta)` to a point, relative to the heading, in (-pi, pi].
pub fn bearing(x: f32, y: f32, theta: f32, tx: f32, ty: f32) -> f32 {
    wrap(atan2(ty - y, tx - x) - theta)
}
