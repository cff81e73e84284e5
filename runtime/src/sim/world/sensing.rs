//! Sensing: the IR sectors and the jaws (one grid query per robot, cached per epoch), the
//! camera's line of sight, bearing noise and sensor dropout draws.

use super::super::geometry::{self, dist, wrap};
use super::super::scenario::OccluderShape;
use super::{TargetSense, TargetState, World, WorldEvent};
use rand::Rng;

impl World {
    /// Every robot's [`TargetSense`] for the epoch just begun, robots taken in the robot
    /// grid's cell order. The same values the lazy path would compute (the sense is a function
    /// of the world between two steps, and nothing between two steps moves a robot or a
    /// target without bumping the epoch); the point is the order: neighbors in the grid query
    /// neighboring target cells, so a team of thousands finds those cells and targets in
    /// cache instead of missing on each robot's in index order.
    pub(super) fn refresh_sense(&mut self) {
        if self.targets_dirty {
            // The slots are the free targets only on a clean grid (step leaves it clean).
            self.rebuild_target_grid();
        }
        for k in 0..self.robot_grid.items_by_cell().len() {
            let order = self.robot_grid.items_by_cell();
            // The robot after next, in this order, is elsewhere in memory: ask for its pose.
            if let Some(r) = order.get(k + 2).and_then(|&j| self.robots.get(j as usize)) {
                crate::prefetch::prefetch_ref(&r.pose);
            }
            let i = order[k] as usize;
            let s = self.sense_targets(i);
            if let Some(slot) = self.sense.get_mut(i) {
                *slot = s;
            }
        }
    }

    /// A free target in the open jaws: in front, within `reach` of the front edge, within
    /// `half_angle` of the heading. The nearest one.
    pub(crate) fn target_in_jaws(&self, i: usize) -> Option<usize> {
        let r = &self.robots[i];
        let p = (r.pose.x, r.pose.y);
        let max_d = self.sc.robots.radius + self.sc.gripper.reach;
        let mut best: Option<(f64, usize)> = None;
        self.target_grid.for_each_near(p, max_d, |t| {
            let tg = &self.targets[t];
            if tg.state != TargetState::Free {
                return;
            }
            let d = dist(p, tg.pos);
            let rel = wrap((tg.pos.1 - p.1).atan2(tg.pos.0 - p.0) - r.pose.theta);
            if d <= max_d
                && rel.abs() <= self.sc.gripper.half_angle
                && best.is_none_or(|(bd, _)| d < bd)
            {
                best = Some((d, t));
            }
        });
        best.map(|(_, t)| t)
    }

    /// Robot `i`'s IR sectors and jaws, from the cache when nothing moved since they were read.
    pub(crate) fn target_sense(&mut self, i: usize) -> TargetSense {
        self.sense_used = true;
        if self.targets_dirty {
            // A drop away from home since the last step: list the target at its new place.
            self.rebuild_target_grid();
        }
        if let Some(s) = self.sense.get(i) {
            if s.epoch == self.sense_epoch {
                return *s;
            }
        }
        let s = self.sense_targets(i);
        if let Some(slot) = self.sense.get_mut(i) {
            *slot = s;
        }
        s
    }

    /// One grid query answering what [`World::ir_sees`] reports for the three sectors and
    /// whether [`World::target_in_jaws`] finds a target: the same distance and bearing tests,
    /// each bearing computed once.
    fn sense_targets(&self, i: usize) -> TargetSense {
        let r = &self.robots[i];
        let p = (r.pose.x, r.pose.y);
        let ir = &self.sc.ir;
        let (front, smin, smax) = (ir.front_half_angle, ir.side_min, ir.side_max);
        let ir_d = self.sc.robots.radius + ir.range;
        let jaw_d = self.sc.robots.radius + self.sc.gripper.reach;
        let half = self.sc.gripper.half_angle;
        let mut s = TargetSense {
            epoch: self.sense_epoch,
            ..TargetSense::default()
        };
        // The grid is clean here (both callers rebuild a dirty one first), so the slots are
        // exactly the free targets at their places.
        let slots = &self.target_slots;
        self.target_grid
            .for_each_slot_near(p, ir_d.max(jaw_d), |k| {
                let Some(tg) = slots.get(k) else {
                    return;
                };
                if !tg.free {
                    return;
                }
                let d = dist(p, tg.pos);
                if d > ir_d && d > jaw_d {
                    return;
                }
                let rel = wrap((tg.pos.1 - p.1).atan2(tg.pos.0 - p.0) - r.pose.theta);
                if d <= ir_d {
                    s.ir_front |= rel >= -front && rel <= front;
                    s.ir_left |= rel >= smin && rel <= smax;
                    s.ir_right |= rel >= -smax && rel <= -smin;
                }
                s.in_jaws |= d <= jaw_d && rel.abs() <= half;
            });
        s
    }

    /// Whether a free target is within IR range (from the robot's edge) in the sector
    /// `[lo, hi]` of bearings relative to the heading.
    #[cfg(test)]
    pub(crate) fn ir_sees(&self, i: usize, lo: f64, hi: f64) -> bool {
        let r = &self.robots[i];
        let p = (r.pose.x, r.pose.y);
        let max_d = self.sc.robots.radius + self.sc.ir.range;
        let mut hit = false;
        self.target_grid.for_each_near(p, max_d, |t| {
            if hit {
                return;
            }
            let tg = &self.targets[t];
            if tg.state != TargetState::Free {
                return;
            }
            if dist(p, tg.pos) <= max_d {
                let rel = wrap((tg.pos.1 - p.1).atan2(tg.pos.0 - p.0) - r.pose.theta);
                if rel >= lo && rel <= hi {
                    hit = true;
                }
            }
        });
        hit
    }

    /// Whether the line of sight from robot `i`'s camera to `to` is clear of other robots
    /// (except `ignore`) and of the spectators active at `now_ms`.
    pub(crate) fn line_clear(
        &self,
        i: usize,
        to: (f64, f64),
        ignore: Option<usize>,
        now_ms: u32,
    ) -> bool {
        let r = &self.robots[i];
        let from = (r.pose.x, r.pose.y);
        let rad = self.sc.robots.radius;
        let robots = &self.robots;
        let blocked_by_robot = self.robot_grid.any_along(from, to, rad, |j| {
            j != i
                && Some(j) != ignore
                && geometry::segment_hits_disc(from, to, (robots[j].pose.x, robots[j].pose.y), rad)
        });
        if blocked_by_robot {
            return false;
        }
        !self.sc.faults.occluders.iter().any(|o| {
            o.active(now_ms)
                && match o.shape {
                    OccluderShape::Disc { center, radius } => {
                        geometry::segment_hits_disc(from, to, center, radius)
                    }
                    OccluderShape::Segment { a, b } => geometry::segments_cross(from, to, a, b),
                }
        })
    }

    /// Bearing noise draw.
    pub(crate) fn noise(&mut self, i: usize) -> f64 {
        let sigma = self.sc.camera.bearing_sigma;
        if sigma <= 0.0 {
            return 0.0;
        }
        match rand_distr::Normal::new(0.0, sigma) {
            Ok(n) => self.rngs[i].camera.sample(n),
            Err(_) => 0.0,
        }
    }

    /// A sensor dropout draw: true when this read is lost.
    pub(crate) fn dropped(&mut self, i: usize, what: &'static str, now_ms: u32) -> bool {
        let p = self.sc.faults.sensor_dropout;
        let lost = p > 0.0 && self.rngs[i].dropout.random::<f64>() < p;
        if lost {
            self.events.push(WorldEvent::Dropout {
                robot: i,
                what,
                t_ms: now_ms,
            });
        }
        lost
    }
}
