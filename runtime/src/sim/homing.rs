//! Visual homing after Weber, Venkatesh & Srinivasan (1999), the paper's eqs. 1-3: a place is
//! a snapshot of landmark bearings; from elsewhere each landmark contributes a correction
//! vector perpendicular to its current bearing, sized by its bearing error, and the robot moves
//! along the resultant R.
//!
//! Bearings here are compass-referenced (world frame): the method compares snapshots taken at
//! different headings, so both must share a reference direction (Weber et al. assume a
//! compass). Knows angles only; must not know the camera or the world.

use super::geometry::wrap;
use std::f64::consts::FRAC_PI_2;

/// The resultant R = sum of V_i (eq. 1), with V_i = |theta_i - beta_i| at angle delta_i (eq. 2),
/// delta_i = beta_i + 90 deg when theta_i < beta_i, else beta_i - 90 deg (eq. 3); theta_i is
/// landmark i's bearing from home, beta_i from here. Differences are taken modulo 2 pi.
pub fn homing_vector(current: [f64; 3], home: [f64; 3]) -> (f64, f64) {
    let mut r = (0.0, 0.0);
    for (beta, theta) in current.iter().zip(home.iter()) {
        let err = wrap(theta - beta);
        let delta = if err < 0.0 {
            beta + FRAC_PI_2
        } else {
            beta - FRAC_PI_2
        };
        let m = err.abs();
        r.0 += m * delta.cos();
        r.1 += m * delta.sin();
    }
    r
}

/// The direction of R (world frame, radians).
pub fn homing_direction(current: [f64; 3], home: [f64; 3]) -> f64 {
    let (x, y) = homing_vector(current, home);
    y.atan2(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn bearings(p: (f64, f64), lm: &[(f64, f64); 3]) -> [f64; 3] {
        let mut b = [0.0; 3];
        for (o, l) in b.iter_mut().zip(lm) {
            *o = (l.1 - p.1).atan2(l.0 - p.0);
        }
        b
    }

    #[test]
    fn at_home_the_resultant_vanishes() {
        let lm = [(0.0, -2.0), (0.0, 0.0), (0.0, 2.0)];
        let h = bearings((1.5, 0.0), &lm);
        let (x, y) = homing_vector(h, h);
        assert!(x.abs() < 1e-12 && y.abs() < 1e-12);
    }

    /// From random starts in the lab arena, stepping 5 cm along R reaches within 0.5 m of home.
    #[test]
    fn stepping_along_r_converges_to_home() {
        let lm = [(0.0, -2.0), (0.0, 0.0), (0.0, 2.0)];
        let home = (1.5, 0.0);
        let snap = bearings(home, &lm);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..100 {
            let mut p = (rng.random_range(0.5..8.0), rng.random_range(-4.0..4.0));
            let mut reached = false;
            for _ in 0..2000 {
                if crate::sim::geometry::dist(p, home) < 0.5 {
                    reached = true;
                    break;
                }
                let d = homing_direction(bearings(p, &lm), snap);
                p = (p.0 + 0.05 * d.cos(), p.1 + 0.05 * d.sin());
            }
            assert!(reached, "did not reach home, ended at {p:?}");
        }
    }
}
