//! The range sensor's geometry: how far a robot's front edge is from the nearest wall,
//! obstacle or other robot straight ahead, within `sonar.range`.

use super::World;

/// Distance along the ray `p + t d` (|d| = 1, t >= 0) to where it enters the rectangle
/// `[min, max]`, if it does.
fn ray_enters_rect(p: (f64, f64), d: (f64, f64), min: (f64, f64), max: (f64, f64)) -> Option<f64> {
    let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
    for (o, v, a, b) in [(p.0, d.0, min.0, max.0), (p.1, d.1, min.1, max.1)] {
        if v.abs() < 1e-12 {
            if o < a || o > b {
                return None;
            }
        } else {
            let (t1, t2) = ((a - o) / v, (b - o) / v);
            lo = lo.max(t1.min(t2));
            hi = hi.min(t1.max(t2));
        }
    }
    (lo <= hi).then_some(lo)
}

/// Distance along the ray to where it leaves the rectangle it starts in.
fn ray_leaves_rect(p: (f64, f64), d: (f64, f64), min: (f64, f64), max: (f64, f64)) -> f64 {
    let exit = |o: f64, v: f64, a: f64, b: f64| {
        if v > 1e-12 {
            (b - o) / v
        } else if v < -1e-12 {
            (a - o) / v
        } else {
            f64::INFINITY
        }
    };
    exit(p.0, d.0, min.0, max.0)
        .min(exit(p.1, d.1, min.1, max.1))
        .max(0.0)
}

/// Distance along the ray to a disc of radius `r` at `c`, if it reaches it.
fn ray_hits_disc(p: (f64, f64), d: (f64, f64), c: (f64, f64), r: f64) -> Option<f64> {
    let (wx, wy) = (c.0 - p.0, c.1 - p.1);
    let along = wx * d.0 + wy * d.1;
    let perp2 = (wx * wx + wy * wy) - along * along;
    if along < 0.0 || perp2 > r * r {
        return None;
    }
    Some((along - (r * r - perp2).sqrt()).max(0.0))
}

impl World {
    /// The `sonar` reading of robot `i`: metres from its front edge to the nearest wall,
    /// obstacle or other robot's edge on its heading, at most `sonar.range`.
    pub(crate) fn range_ahead(&self, i: usize) -> f64 {
        let r = &self.robots[i];
        let rad = self.sc.robots.radius;
        let max = self.sc.sonar.range;
        let p = (r.pose.x, r.pose.y);
        let d = (r.pose.theta.cos(), r.pose.theta.sin());
        let b = self.sc.arena.bounds();
        let mut t = ray_leaves_rect(p, d, b.min, b.max);
        for o in &self.sc.arena.obstacles {
            if let Some(h) = ray_enters_rect(p, d, o.min, o.max) {
                t = t.min(h);
            }
        }
        let to = (p.0 + d.0 * (rad + max), p.1 + d.1 * (rad + max));
        let robots = &self.robots;
        self.robot_grid.any_along(p, to, rad, |j| {
            if j != i {
                // From our center to the other robot's edge along the heading.
                let c = (robots[j].pose.x, robots[j].pose.y);
                if let Some(h) = ray_hits_disc(p, d, c, rad) {
                    t = t.min(h);
                }
            }
            false
        });
        (t - rad).clamp(0.0, max)
    }
}
