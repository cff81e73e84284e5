//! Properties of the value primitives (`mindart_lang::sem`, `mindart_lang::mathf`), rules
//! D-arith, D-builtin, D-random: defined for every input, NaN and infinities included.

use mindart_lang::{mathf, sem};
use proptest::prelude::*;

fn in_range(a: f32) -> bool {
    a > -mathf::PI && a <= mathf::PI
}

/// D-builtin: `wrap` ends and lands in (-pi, pi] for every f32, NaN and ±inf give 0; small
/// angles keep their value (the bounded rewrite changes nothing where the old loop ended fast).
#[test]
fn d_builtin_wrap_is_total_at_the_extremes() {
    for a in [
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        1e30,
        -1e30,
        f32::MAX,
        f32::MIN,
        1.35e10,
        -2.0e10,
        mathf::PI,
        -mathf::PI,
        0.0,
        -0.0,
    ] {
        let w = mathf::wrap(a);
        assert!(in_range(w) || (a == 0.0 && w == 0.0), "wrap({a}) = {w}");
    }
    assert_eq!(mathf::wrap(f32::NAN), 0.0);
    assert_eq!(mathf::wrap(f32::INFINITY), 0.0);
    assert_eq!(mathf::wrap(1.0), 1.0);
    assert_eq!(mathf::wrap(mathf::PI), mathf::PI);
    assert!((mathf::wrap(3.0 * mathf::PI) - mathf::PI).abs() < 1e-5);
}

/// D-arith: the int primitives wrap and never panic; division by zero gives 0.
#[test]
fn d_arith_int_extremes() {
    assert_eq!(sem::i_add(i32::MAX, 1), i32::MIN);
    assert_eq!(sem::i_div(i32::MIN, -1), i32::MIN);
    assert_eq!(sem::i_div(7, 0), 0);
    assert_eq!(sem::i_abs(i32::MIN), i32::MIN);
    assert_eq!(sem::i_neg(i32::MIN), i32::MIN);
    assert_eq!(sem::f_div(1.0, 0.0), 0.0);
    assert_eq!(sem::f_div(1.0, -0.0), 0.0);
    assert!(sem::f_div(f32::NAN, 1.0).is_nan());
    // ints compare exactly where their f32 images are equal
    assert!(sem::i_lt(16_777_216, 16_777_217));
    assert!(!sem::f_lt(sem::widen(16_777_216), sem::widen(16_777_217)));
}

proptest! {
    /// `wrap` of any f32 bit pattern terminates in (-pi, pi] (or is 0).
    #[test]
    fn d_builtin_wrap_total(bits in any::<u32>()) {
        let a = f32::from_bits(bits);
        let w = mathf::wrap(a);
        prop_assert!(in_range(w) || w == 0.0, "wrap({}) = {}", a, w);
    }

    /// `bearing` is total and in range for any operands.
    #[test]
    fn d_builtin_bearing_total(b in proptest::array::uniform5(any::<u32>())) {
        let [x, y, t, tx, ty] = b.map(f32::from_bits);
        let r = sem::bearing(x, y, t, tx, ty);
        prop_assert!(in_range(r) || r == 0.0, "{}", r);
    }

    /// D-random: an int draw is in [lo, hi) when hi > lo (lo otherwise), for any bounds and
    /// any draw in [0, 1).
    #[test]
    fn d_random_int_in_range(lo in any::<i32>(), hi in any::<i32>(), u in 0.0f32..1.0) {
        let k = sem::i_random(lo, hi, u);
        if hi <= lo {
            prop_assert_eq!(k, lo);
        } else {
            prop_assert!(lo <= k && k < hi, "{} {} {} -> {}", lo, hi, u, k);
        }
    }

    /// D-builtin: min, max and clamp of ints pick one of their arguments, ordered.
    #[test]
    fn d_builtin_int_min_max_clamp(a in any::<i32>(), b in any::<i32>(), c in any::<i32>()) {
        prop_assert_eq!(sem::i_min(a, b), a.min(b));
        prop_assert_eq!(sem::i_max(a, b), a.max(b));
        let x = sem::i_clamp(a, b, c);
        prop_assert!(x == a || x == b || x == c);
    }
}
