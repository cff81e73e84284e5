//! The camera turret's ops: landmark visibility, the landmark scan and localization, homing,
//! finding a beacon, sighting a landmark and its apparent size.

use super::super::geometry::{dist, wrap, Pose};
use super::super::homing;
use super::super::localize;
use super::{World, WorldEvent};

impl World {
    /// Whether robot `i` can resolve landmark `k` (0..3): in range (not closer than
    /// min_view_distance, not beyond max_view_distance), not too oblique, not occluded, and,
    /// when `fov_only` (a single frame), inside the field of view of the turret.
    pub(crate) fn landmark_visible(&self, i: usize, k: usize, now_ms: u32, fov_only: bool) -> bool {
        let Some(&lm) = self.landmarks.get(k) else {
            return false;
        };
        let r = &self.robots[i];
        let p = (r.pose.x, r.pose.y);
        let d = dist(p, lm);
        let cam = &self.sc.camera;
        if d < cam.min_view_distance || d > cam.max_view_distance {
            return false;
        }
        // The angle between the landmark's normal and the ray from the landmark to the camera.
        let ray = (p.1 - lm.1).atan2(p.0 - lm.0);
        if wrap(ray - self.frame.facing).abs() >= cam.max_oblique {
            return false;
        }
        if fov_only {
            let rel = wrap((lm.1 - p.1).atan2(lm.0 - p.0) - r.pose.theta);
            if wrap(rel - r.turret).abs() > cam.fov / 2.0 {
                return false;
            }
        }
        self.line_clear(i, lm, None, now_ms)
    }

    /// Measured bearings (relative to the heading, noisy) to the three landmarks, or none when
    /// one is not resolved. The turret is panned: it ends pointing at landmark 3.
    pub(crate) fn scan_landmarks(&mut self, i: usize, now_ms: u32) -> Option<[f64; 3]> {
        let mut phi = [0.0; 3];
        let mut ok = true;
        for k in 0..3 {
            if !self.landmark_visible(i, k, now_ms, false) {
                ok = false;
            }
        }
        let pose = self.robots[i].pose;
        let exact = localize::bearings_from(pose, &self.landmarks);
        let limit = self.sc.camera.turret_limit;
        self.robots[i].turret = exact[2].clamp(-limit, limit);
        if !ok {
            return None;
        }
        for (k, out) in phi.iter_mut().enumerate() {
            *out = wrap(exact[k] + self.noise(i));
        }
        Some(phi)
    }

    /// The `localize` op's result: a world-frame pose, or none.
    pub(crate) fn localize(&mut self, i: usize, now_ms: u32) -> Option<Pose> {
        let dropped = self.dropped(i, "localize", now_ms);
        let fix = self.scan_landmarks(i, now_ms).and_then(|phi| {
            localize::localize_from_bearings(phi, self.sc.landmarks.l1, self.sc.landmarks.l2)
        });
        let fix = if dropped {
            None
        } else {
            fix.map(|p| self.frame.pose_to_world(p))
        };
        self.metrics.localizations_attempted += 1;
        if fix.is_some() {
            self.metrics.localizations_succeeded += 1;
        }
        let truth = self.robots[i].pose;
        self.events.push(WorldEvent::Localized {
            robot: i,
            ok: fix.is_some(),
            estimate: fix.map(|p| (p.x, p.y, p.theta)),
            truth: (truth.x, truth.y, truth.theta),
            t_ms: now_ms,
        });
        fix
    }

    /// The `home_direction` op: the homing direction relative to the heading.
    pub(crate) fn home_direction(&mut self, i: usize, now_ms: u32) -> Option<f64> {
        let dropped = self.dropped(i, "home_direction", now_ms);
        let phi = self.scan_landmarks(i, now_ms)?;
        if dropped {
            return None;
        }
        let theta = self.robots[i].pose.theta;
        let current = [phi[0] + theta, phi[1] + theta, phi[2] + theta];
        let dir = homing::homing_direction(current, self.home_snapshot);
        Some(wrap(dir - theta))
    }

    /// The `find_beacon` op: the nearest lit beacon of another live robot within range, inside
    /// the turret's field of view and not occluded; its bearing relative to the heading.
    pub(crate) fn find_beacon(&mut self, i: usize, now_ms: u32) -> Option<f64> {
        if self.dropped(i, "find_beacon", now_ms) {
            return None;
        }
        let r = &self.robots[i];
        let p = (r.pose.x, r.pose.y);
        let range = self.sc.beacon.range;
        let half_fov = self.sc.camera.fov / 2.0;
        let (theta, turret) = (r.pose.theta, r.turret);
        let mut cands: Vec<(f64, usize, f64)> = Vec::new();
        let robots = &self.robots;
        self.robot_grid.for_each_near(p, range, |j| {
            let o = &robots[j];
            if j == i || !o.beacon || now_ms >= o.death_ms {
                return;
            }
            let q = (o.pose.x, o.pose.y);
            let d = dist(p, q);
            if d > range {
                return;
            }
            let rel = wrap((q.1 - p.1).atan2(q.0 - p.0) - theta);
            if wrap(rel - turret).abs() <= half_fov {
                cands.push((d, j, rel));
            }
        });
        cands.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let found = cands.into_iter().find(|&(_, j, _)| {
            let q = (self.robots[j].pose.x, self.robots[j].pose.y);
            self.line_clear(i, q, Some(j), now_ms)
        });
        let (_, _, rel) = found?;
        Some(wrap(rel + self.noise(i)))
    }

    fn landmark_of_color(&self, c: u8) -> Option<usize> {
        self.sc.landmarks.colors.iter().position(|&x| x == c)
    }

    /// The `sight_landmark` op: one frame where the turret points.
    pub(crate) fn sight_landmark(&mut self, i: usize, c: u8, now_ms: u32) -> Option<f64> {
        if self.dropped(i, "sight_landmark", now_ms) {
            return None;
        }
        let k = self.landmark_of_color(c)?;
        if !self.landmark_visible(i, k, now_ms, true) {
            return None;
        }
        let exact = localize::bearings_from(self.robots[i].pose, &self.landmarks)[k];
        Some(wrap(exact + self.noise(i)))
    }

    /// The `landmark_size` op: apparent height over image height, in [0, 1]; 0 if unseen.
    pub(crate) fn landmark_size(&mut self, i: usize, c: u8, now_ms: u32) -> f64 {
        if self.dropped(i, "landmark_size", now_ms) {
            return 0.0;
        }
        let Some(k) = self.landmark_of_color(c) else {
            return 0.0;
        };
        // The size needs the landmark in view; closeness below min_view_distance is what the
        // size test is for (the lab's "landmark fills the view" home test), so it counts.
        let r = &self.robots[i];
        let p = (r.pose.x, r.pose.y);
        let lm = self.landmarks[k];
        let d = dist(p, lm).max(1e-3);
        let cam = &self.sc.camera;
        let rel = wrap((lm.1 - p.1).atan2(lm.0 - p.0) - r.pose.theta);
        let ray = (p.1 - lm.1).atan2(p.0 - lm.0);
        if d > cam.max_view_distance
            || wrap(rel - r.turret).abs() > cam.fov / 2.0
            || wrap(ray - self.frame.facing).abs() >= cam.max_oblique
            || !self.line_clear(i, lm, None, now_ms)
        {
            return 0.0;
        }
        let angular = 2.0 * (self.sc.landmarks.height / 2.0 / d).atan();
        (angular / cam.vertical_fov).min(1.0)
    }
}
