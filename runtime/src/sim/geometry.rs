//! Plane geometry of the world (f64, world frame: x east, y north, angles counter-clockwise
//! from +x): angle wrapping, disc against rectangle, segment against disc and segment.
//! Knows shapes only; must not know robots, sensors or the scenario's keys.

use super::scenario::Rect;
use std::f64::consts::PI;

/// A pose in a plane frame: position and heading (radians from the frame's +x).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

/// Wrap an angle into (-pi, pi].
pub fn wrap(a: f64) -> f64 {
    if !a.is_finite() {
        return 0.0;
    }
    let mut r = a % (2.0 * PI);
    if r > PI {
        r -= 2.0 * PI;
    } else if r <= -PI {
        r += 2.0 * PI;
    }
    r
}

pub fn dist(a: (f64, f64), b: (f64, f64)) -> f64 {
    // Not `hypot`: its overflow guard costs a third of a step, and world coordinates are small.
    dist2(a, b).sqrt()
}

pub fn dist2(a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (a.0 - b.0, a.1 - b.1);
    dx * dx + dy * dy
}

/// Closest point of a rectangle to `p`.
pub fn closest_in_rect(p: (f64, f64), r: &Rect) -> (f64, f64) {
    (p.0.clamp(r.min.0, r.max.0), p.1.clamp(r.min.1, r.max.1))
}

/// Whether a disc overlaps a solid rectangle (touching counts within `tol`).
pub fn disc_hits_rect(c: (f64, f64), radius: f64, r: &Rect, tol: f64) -> bool {
    dist(c, closest_in_rect(c, r)) < radius + tol
}

/// Whether a disc sticks out of the arena's inner bounds (touching counts within `tol`).
pub fn disc_leaves_bounds(c: (f64, f64), radius: f64, b: &Rect, tol: f64) -> bool {
    c.0 - radius < b.min.0 + tol
        || c.0 + radius > b.max.0 - tol
        || c.1 - radius < b.min.1 + tol
        || c.1 + radius > b.max.1 - tol
}

/// Distance from `p` to the segment `a`-`b`.
pub fn point_segment_dist(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    dist(p, (a.0 + t * dx, a.1 + t * dy))
}

/// Whether the segment `a`-`b` passes through the open disc (`c`, `radius`).
pub fn segment_hits_disc(a: (f64, f64), b: (f64, f64), c: (f64, f64), radius: f64) -> bool {
    point_segment_dist(c, a, b) < radius
}

fn cross(o: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
}

/// Whether two segments properly cross (shared endpoints and collinear overlaps do not count:
/// an occluder touching the line of sight at one point does not hide a landmark).
pub fn segments_cross(a: (f64, f64), b: (f64, f64), c: (f64, f64), d: (f64, f64)) -> bool {
    let d1 = cross(c, d, a);
    let d2 = cross(c, d, b);
    let d3 = cross(a, b, c);
    let d4 = cross(a, b, d);
    ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_into_half_open_interval() {
        assert!((wrap(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap(-PI) - PI).abs() < 1e-12);
        assert!((wrap(0.5) - 0.5).abs() < 1e-15);
        assert!((wrap(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-12);
    }

    #[test]
    fn segment_tests() {
        assert!(segment_hits_disc((0.0, 0.0), (4.0, 0.0), (2.0, 0.1), 0.15));
        assert!(!segment_hits_disc((0.0, 0.0), (4.0, 0.0), (2.0, 0.2), 0.15));
        // Beyond the segment's end the disc does not block.
        assert!(!segment_hits_disc((0.0, 0.0), (1.0, 0.0), (2.0, 0.0), 0.15));
        assert!(segments_cross(
            (0.0, 0.0),
            (2.0, 2.0),
            (0.0, 2.0),
            (2.0, 0.0)
        ));
        assert!(!segments_cross(
            (0.0, 0.0),
            (1.0, 1.0),
            (0.0, 2.0),
            (2.0, 3.0)
        ));
    }
}
