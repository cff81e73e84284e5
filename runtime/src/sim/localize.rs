//! Three-landmark localization (the paper's Figure 7) and the transform between the
//! localization frame and the world frame.
//!
//! Conventions (derived against exact geometry; the unit tests pin them):
//! - Localization frame: landmark 2 at the origin, the landmarks on the y axis, landmark 1 at
//!   `(0, -L1)`, landmark 3 at `(0, +L2)`; the robot is in the half-plane x > 0 (the paper:
//!   "the robot is only allowed to move in the positive X direction"). The frame's +x is the
//!   landmarks' normal, pointing into the arena.
//! - Bearings `phi_i` are relative to the robot's heading, counter-clockwise positive. Seen from
//!   x > 0, landmark 1 is to the left of landmark 2 and landmark 3 to its right, so
//!   `phi1 > phi2 > phi3` and `gamma1 = phi1 - phi2`, `gamma2 = phi2 - phi3` lie in (0, pi)
//!   (taken modulo 2 pi).
//! - With `a, b, c, d, D` as in the paper, `atan(a/d)` must be the four-quadrant `atan2(a, d)`:
//!   `d` is negative when the angle at landmark 2 between the landmark line and the ray to the
//!   robot exceeds 90 deg, and a one-quadrant `atan` then mirrors the fix. `alpha` is the angle at
//!   landmark 2 from the +y axis to the robot, so `(x, y) = D (sin alpha, cos alpha)`, and
//!   `theta = pi + atan(y/x) - phi2` (the world direction from the robot to the origin is
//!   `pi + atan(y/x)` for x > 0).
//!
//! Knows geometry only; must not know robots, the camera's noise or the IR.

use super::geometry::{wrap, Pose};
use super::scenario::Landmarks;
use std::f64::consts::PI;

/// The robot's pose in the localization frame from the bearings to landmarks 1, 2, 3, or none
/// when they do not determine one (a robot on the landmark line, inconsistent bearings).
pub fn localize_from_bearings(phi: [f64; 3], l1: f64, l2: f64) -> Option<Pose> {
    let g1 = wrap(phi[0] - phi[1]);
    let g2 = wrap(phi[1] - phi[2]);
    if g1 <= 0.0 || g2 <= 0.0 || g1 + g2 >= PI || l1 <= 0.0 || l2 <= 0.0 {
        return None;
    }
    let s12 = (g1 + g2).sin();
    if s12.abs() < 1e-12 {
        return None;
    }
    let a = g1.sin() / l1;
    let b = g2.sin() / l2;
    let c = (g1 + g2).cos() * g1.sin() / l1;
    let d = (b - c) / s12;
    let n = (a * a + d * d).sqrt();
    if n < 1e-12 {
        return None;
    }
    let dd = 1.0 / n;
    let beta = PI - (g1 + g2) - a.atan2(d);
    let alpha = PI - beta - g2;
    let x = dd * alpha.sin();
    let y = dd * alpha.cos();
    if x <= 0.0 || !x.is_finite() || !y.is_finite() {
        return None;
    }
    let theta = wrap(PI + (y / x).atan() - phi[1]);
    Some(Pose { x, y, theta })
}

/// The localization frame placed in the world: its origin (landmark 2) and the world direction
/// of its +x axis (the landmarks' facing).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LandmarkFrame {
    pub origin: (f64, f64),
    pub facing: f64,
}

impl LandmarkFrame {
    pub fn of(lm: &Landmarks) -> LandmarkFrame {
        LandmarkFrame {
            origin: lm.position,
            facing: lm.facing,
        }
    }
    pub fn point_to_world(&self, p: (f64, f64)) -> (f64, f64) {
        let (s, c) = self.facing.sin_cos();
        (
            self.origin.0 + c * p.0 - s * p.1,
            self.origin.1 + s * p.0 + c * p.1,
        )
    }
    pub fn pose_to_world(&self, p: Pose) -> Pose {
        let (x, y) = self.point_to_world((p.x, p.y));
        Pose {
            x,
            y,
            theta: wrap(p.theta + self.facing),
        }
    }
    pub fn pose_from_world(&self, p: Pose) -> Pose {
        let (s, c) = self.facing.sin_cos();
        let (dx, dy) = (p.x - self.origin.0, p.y - self.origin.1);
        Pose {
            x: c * dx + s * dy,
            y: -s * dx + c * dy,
            theta: wrap(p.theta - self.facing),
        }
    }
}

/// World positions of landmarks 1, 2, 3.
pub fn landmark_positions(lm: &Landmarks) -> [(f64, f64); 3] {
    let f = LandmarkFrame::of(lm);
    [
        f.point_to_world((0.0, -lm.l1)),
        f.point_to_world((0.0, 0.0)),
        f.point_to_world((0.0, lm.l2)),
    ]
}

/// Exact bearings (relative to the heading) from a world pose to world points.
pub fn bearings_from(pose: Pose, points: &[(f64, f64); 3]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip(points) {
        *o = wrap((p.1 - pose.y).atan2(p.0 - pose.x) - pose.theta);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn exact_phi(p: Pose, l1: f64, l2: f64) -> [f64; 3] {
        bearings_from(p, &[(0.0, -l1), (0.0, 0.0), (0.0, l2)])
    }

    /// A hand-computed vector (no published one is reachable offline, so it is derived here).
    /// L1 = L2 = 2 m, robot at (2, -2) facing -x (theta = pi), landmark 1 dead ahead:
    /// phi1 = 0; landmark 2 at (0, 0) lies at world angle 3pi/4, so phi2 = -pi/4; landmark 3 at
    /// (0, 2) lies at world angle pi - atan 2, so phi3 = -atan 2.
    /// gamma1 = pi/4, gamma2 = atan 2 - pi/4 = atan(1/3), gamma1 + gamma2 = atan 2.
    /// a = sin(pi/4)/2 = sqrt2/4; b = sin(atan(1/3))/2 = 1/(2 sqrt10);
    /// c = cos(atan 2) sin(pi/4)/2 = (1/sqrt5)(sqrt2/2)/2 = 1/(2 sqrt10) = b, so d = 0
    /// (the case where a one-quadrant atan(a/d) is undefined: atan2(a, 0) = pi/2).
    /// D = 1/a = 2 sqrt2; beta = pi - atan 2 - pi/2; alpha = pi - beta - gamma2 = 3pi/4;
    /// x = 2 sqrt2 sin(3pi/4) = 2, y = 2 sqrt2 cos(3pi/4) = -2; theta = pi + atan(-1) + pi/4 = pi.
    #[test]
    fn hand_computed_vector_with_d_zero() {
        let phi = [0.0, -PI / 4.0, -(2.0f64).atan()];
        let p = localize_from_bearings(phi, 2.0, 2.0);
        let p = p.unwrap_or(Pose {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
        });
        assert!((p.x - 2.0).abs() < 1e-12, "{p:?}");
        assert!((p.y + 2.0).abs() < 1e-12, "{p:?}");
        assert!(wrap(p.theta - PI).abs() < 1e-12, "{p:?}");
    }

    /// L1 = L2 = 2 m, robot at (2, 0) facing landmark 2: phi = (pi/4, 0, -pi/4); gamma1 =
    /// gamma2 = pi/4; a = b = d = sqrt2/4, c = 0; D = 2; beta = pi/4; alpha = pi/2; (x, y) = (2, 0).
    #[test]
    fn hand_computed_vector_on_axis() {
        let p = localize_from_bearings([PI / 4.0, 0.0, -PI / 4.0], 2.0, 2.0);
        let p = p.unwrap_or(Pose {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
        });
        assert!((p.x - 2.0).abs() < 1e-12 && p.y.abs() < 1e-12);
        assert!(wrap(p.theta - PI).abs() < 1e-12);
    }

    #[test]
    fn on_the_landmark_line_is_none() {
        // x = 0: all three bearings collinear, gamma1 + gamma2 = pi.
        assert!(localize_from_bearings([PI / 2.0, 0.0, -PI / 2.0], 2.0, 2.0).is_none());
        assert!(localize_from_bearings([0.0, 0.0, 0.0], 2.0, 2.0).is_none());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        #[test]
        fn exact_bearings_recover_the_pose(
            x in 0.2f64..12.0, y in -10.0f64..10.0, th in -PI..PI,
            l1 in 0.5f64..6.0, l2 in 0.5f64..6.0,
        ) {
            let truth = Pose { x, y, theta: th };
            let p = localize_from_bearings(exact_phi(truth, l1, l2), l1, l2);
            prop_assert!(p.is_some());
            let p = p.unwrap_or(truth);
            prop_assert!((p.x - x).abs() < 1e-9 && (p.y - y).abs() < 1e-9, "{:?} vs {:?}", p, truth);
            prop_assert!(wrap(p.theta - th).abs() < 1e-9);
        }

        #[test]
        fn frame_round_trip(ox in -5.0f64..5.0, oy in -5.0f64..5.0, f in -PI..PI,
                            x in -5.0f64..5.0, y in -5.0f64..5.0, th in -PI..PI) {
            let fr = LandmarkFrame { origin: (ox, oy), facing: f };
            let p = Pose { x, y, theta: th };
            let q = fr.pose_from_world(fr.pose_to_world(p));
            prop_assert!((q.x - x).abs() < 1e-9 && (q.y - y).abs() < 1e-9);
            prop_assert!(wrap(q.theta - th).abs() < 1e-9);
        }
    }
}
