//! Sample statistics for the tables: mean, sample standard deviation, and the one-tailed
//! Welch two-sample t-test the paper used to compare each localization strategy with "no
//! localize" (H1: the strategy's mean time is lower).
//!
//! Plain numbers in, plain numbers out; knows nothing of runs, conditions or tables.

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Size, mean and sample standard deviation (n − 1 in the denominator) of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub n: usize,
    /// `None` for an empty sample.
    pub mean: Option<f64>,
    /// `None` for fewer than two values.
    pub sd: Option<f64>,
}

pub fn summarize(xs: &[f64]) -> Summary {
    let n = xs.len();
    let mean = (n > 0).then(|| xs.iter().sum::<f64>() / n as f64);
    let sd = match mean {
        Some(m) if n > 1 => {
            let ss: f64 = xs.iter().map(|x| (x - m) * (x - m)).sum();
            Some((ss / (n - 1) as f64).sqrt())
        }
        _ => None,
    };
    Summary { n, mean, sd }
}

/// A Welch t-test's statistic, Welch–Satterthwaite degrees of freedom and one-tailed p.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Welch {
    pub t: f64,
    pub df: f64,
    pub p: f64,
}

/// One-tailed Welch test of H1: mean(x) < mean(y), against H0: the means are equal.
///
/// t = (x̄ − ȳ) / √(sx²/nx + sy²/ny), df = (sx²/nx + sy²/ny)² / ((sx²/nx)²/(nx−1) +
/// (sy²/ny)²/(ny−1)), p = P(T_df ≤ t). `None` when the test is undefined: fewer than two
/// values on a side, a non-finite value, or both samples without spread (a zero standard
/// error).
pub fn welch_one_tailed_less(x: &[f64], y: &[f64]) -> Option<Welch> {
    if x.iter().chain(y).any(|v| !v.is_finite()) {
        return None;
    }
    let sx = summarize(x);
    let sy = summarize(y);
    let (mx, vx) = (sx.mean?, sx.sd?.powi(2) / sx.n as f64);
    let (my, vy) = (sy.mean?, sy.sd?.powi(2) / sy.n as f64);
    let se2 = vx + vy;
    if se2 <= 0.0 {
        return None;
    }
    let t = (mx - my) / se2.sqrt();
    let df = se2 * se2 / (vx * vx / (sx.n - 1) as f64 + vy * vy / (sy.n - 1) as f64);
    let dist = StudentsT::new(0.0, 1.0, df).ok()?;
    Some(Welch {
        t,
        df,
        p: dist.cdf(t),
    })
}

/// Two-sided Welch test of x against y: the one-tailed test's t and df, and p = 2 min(P(T ≤ t),
/// P(T ≥ t)) (EXP-26).
pub fn welch_two_sided(x: &[f64], y: &[f64]) -> Option<Welch> {
    let w = welch_one_tailed_less(x, y)?;
    Some(Welch {
        p: (2.0 * w.p.min(1.0 - w.p)).min(1.0),
        ..w
    })
}

/// The paper's significance level (95% confidence).
pub const ALPHA: f64 = 0.05;
