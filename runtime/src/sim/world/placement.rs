//! Where things are put: the start layout of targets (uniform or clumped) and of robots (home
//! or scattered), scripted placement for tests, and the spatial grids rebuilt after a move.

use super::super::geometry::{self, dist, wrap, Pose};
use super::super::scenario::{Layout, Rect, Scenario, StartPlacement};
use super::{rng_for, Stream, Target, TargetSlot, TargetState, World, CONTACT_TOL};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

impl World {
    /// Put a robot somewhere (tests, scripted set-ups). Clears its bumpers.
    pub fn place_robot(&mut self, robot: usize, x: f64, y: f64, theta: f64) {
        if let Some(r) = self.robots.get_mut(robot) {
            r.pose = Pose {
                x,
                y,
                theta: wrap(theta),
            };
            r.bump_front = false;
            r.bump_rear = false;
            r.last_path_point = (x, y);
        }
        self.sense_epoch += 1;
        self.rebuild_robot_grid();
    }

    /// Put a target somewhere (free). Tests and scripted set-ups.
    pub fn place_target(&mut self, target: usize, x: f64, y: f64) {
        if let Some(t) = self.targets.get_mut(target) {
            t.pos = (x, y);
            if matches!(t.state, TargetState::Free) {
                self.targets_dirty = true;
            }
        }
        self.rebuild_target_grid();
    }

    pub(crate) fn rebuild_robot_grid(&mut self) {
        let robots = &self.robots;
        self.robot_grid
            .rebuild(robots.iter().map(|r| Some((r.pose.x, r.pose.y))));
    }

    pub(crate) fn rebuild_target_grid(&mut self) {
        let targets = &self.targets;
        self.target_grid
            .rebuild(targets.iter().map(|t| match t.state {
                TargetState::Free => Some(t.pos),
                _ => None,
            }));
        // Even when no target changed cell the slots are refreshed: a free target may have
        // been placed elsewhere within its cell.
        self.target_slots.clear();
        self.target_slots
            .extend(self.target_grid.items_by_cell().iter().map(|&t| {
                let tg = &targets[t as usize];
                TargetSlot {
                    pos: tg.pos,
                    free: tg.state == TargetState::Free,
                }
            }));
        self.targets_dirty = false;
        self.sense_epoch += 1;
    }
}

/// Whether a point is free for a target: inside the arena by `clear`, away from obstacles by
/// `clear`, from home by `home_clear`.
fn target_spot_ok(sc: &Scenario, p: (f64, f64), clear: f64, home_clear: f64) -> bool {
    let b = sc.arena.bounds();
    let inner = Rect {
        min: (b.min.0 + clear, b.min.1 + clear),
        max: (b.max.0 - clear, b.max.1 - clear),
    };
    inner.contains(p)
        && !sc
            .arena
            .obstacles
            .iter()
            .any(|o| dist(p, geometry::closest_in_rect(p, o)) < clear)
        && dist(p, sc.home.position) >= home_clear
}

pub(super) fn place_targets(sc: &Scenario, layout: Layout, seed: u64) -> Vec<Target> {
    let mut rng = rng_for(seed, u64::MAX, Stream::Layout as u64);
    let b = sc.arena.bounds();
    let t = &sc.targets;
    let sample = |rng: &mut ChaCha8Rng| {
        (
            rng.random_range(b.min.0..=b.max.0),
            rng.random_range(b.min.1..=b.max.1),
        )
    };
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(t.count);
    match layout {
        Layout::Uniform => {
            for _ in 0..t.count {
                let mut chosen = None;
                for attempt in 0..1_000 {
                    let p = sample(&mut rng);
                    // After many failures, drop the separation rule rather than give up.
                    let sep_ok = attempt > 100 || out.iter().all(|q| dist(p, *q) >= t.separation);
                    if target_spot_ok(sc, p, t.wall_clearance, t.home_clearance) && sep_ok {
                        chosen = Some(p);
                        break;
                    }
                }
                out.push(chosen.unwrap_or_else(|| sample(&mut rng)));
            }
        }
        Layout::Clumped => {
            let mut center = None;
            for _ in 0..10_000 {
                let p = sample(&mut rng);
                if target_spot_ok(
                    sc,
                    p,
                    t.wall_clearance + t.cache_radius,
                    t.home_clearance + t.cache_radius,
                ) {
                    center = Some(p);
                    break;
                }
            }
            let c =
                center.unwrap_or_else(|| ((b.min.0 + b.max.0) / 2.0, (b.min.1 + b.max.1) / 2.0));
            for _ in 0..t.count {
                let mut chosen = None;
                for attempt in 0..200 {
                    let rr = t.cache_radius * rng.random::<f64>().sqrt();
                    let a = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                    let p = (c.0 + rr * a.cos(), c.1 + rr * a.sin());
                    let sep_ok = attempt > 100 || out.iter().all(|q| dist(p, *q) >= t.separation);
                    if sep_ok {
                        chosen = Some(p);
                        break;
                    }
                }
                out.push(chosen.unwrap_or(c));
            }
        }
    }
    out.into_iter()
        .map(|pos| Target {
            pos,
            state: TargetState::Free,
        })
        .collect()
}

pub(super) fn place_robots(sc: &Scenario, n: usize, seed: u64) -> Vec<Pose> {
    let b = sc.arena.bounds();
    let r = sc.robots.radius;
    // Inside the walls; an arena narrower than a robot gets its center line.
    let axis = |v: f64, lo: f64, hi: f64| {
        let (lo, hi) = (lo + r + CONTACT_TOL, hi - r - CONTACT_TOL);
        if lo <= hi {
            v.clamp(lo, hi)
        } else {
            (lo + hi) / 2.0
        }
    };
    let clampp = |p: (f64, f64)| (axis(p.0, b.min.0, b.max.0), axis(p.1, b.min.1, b.max.1));
    match sc.robots.start {
        StartPlacement::Home => {
            let cols = (n as f64).sqrt().ceil().max(1.0) as usize;
            let h = sc.robots.start_heading;
            let (s, c) = h.sin_cos();
            let sp = sc.robots.start_spacing;
            (0..n)
                .map(|k| {
                    let row = (k / cols) as f64;
                    let col = (k % cols) as f64 - (cols as f64 - 1.0) / 2.0;
                    // Rows stack behind the first, columns spread across the heading.
                    let along = -row * sp;
                    let across = col * sp;
                    let p = (
                        sc.robots.start_position.0 + along * c - across * s,
                        sc.robots.start_position.1 + along * s + across * c,
                    );
                    let p = clampp(p);
                    Pose {
                        x: p.0,
                        y: p.1,
                        theta: wrap(h),
                    }
                })
                .collect()
        }
        StartPlacement::Scattered => {
            // A jittered lattice: one robot per cell in a random order of cells, so no two
            // overlap and placement is O(n).
            let mut rng = rng_for(seed, u64::MAX, Stream::Start as u64);
            let (w, hgt) = (sc.arena.width, sc.arena.height);
            let cell = (w * hgt / n as f64).sqrt();
            let cols = ((w / cell).floor() as usize).max(1);
            let mut rows = ((hgt / cell).floor() as usize).max(1);
            while cols * rows < n {
                rows += 1;
            }
            let (cw, ch) = (w / cols as f64, hgt / rows as f64);
            let mut cells: Vec<usize> = (0..cols * rows).collect();
            for k in (1..cells.len()).rev() {
                let j = rng.random_range(0..=k);
                cells.swap(k, j);
            }
            let margin = (r + CONTACT_TOL).min(cw / 2.0).min(ch / 2.0);
            cells
                .into_iter()
                .take(n)
                .map(|cidx| {
                    let (cx, cy) = ((cidx % cols) as f64, (cidx / cols) as f64);
                    let jx = rng.random_range(margin..=(cw - margin).max(margin));
                    let jy = rng.random_range(margin..=(ch - margin).max(margin));
                    let p = clampp((b.min.0 + cx * cw + jx, b.min.1 + cy * ch + jy));
                    let th = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                    Pose {
                        x: p.0,
                        y: p.1,
                        theta: th,
                    }
                })
                .collect()
        }
    }
}
