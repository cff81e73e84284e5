//! Physics: [`World::step`] drives each robot (or runs its `turn`), moves the turret servo,
//! resolves wall, obstacle and robot-robot contacts, applies the gripper and carries held
//! targets; contacts press the bumpers.

use super::super::geometry::{self, dist, wrap, Pose};
use super::{OpKind, TargetState, World, WorldEvent, CONTACT_TOL, PATH_STEP};

impl World {
    /// Whether the disc at `c` overlaps a wall or an obstacle.
    fn blocked(&self, c: (f64, f64), tol: f64) -> bool {
        let r = self.sc.robots.radius;
        geometry::disc_leaves_bounds(c, r, &self.sc.arena.bounds(), -tol)
            || self
                .sc
                .arena
                .obstacles
                .iter()
                .any(|o| geometry::disc_hits_rect(c, r, o, tol))
    }

    /// The direction (world angle) from `c` to the nearest wall or obstacle point it touches.
    fn contact_direction(&self, c: (f64, f64)) -> Option<f64> {
        let r = self.sc.robots.radius;
        let b = self.sc.arena.bounds();
        let mut best: Option<(f64, f64)> = None;
        let mut consider = |gap: f64, dir: f64| {
            if gap < CONTACT_TOL && best.is_none_or(|(g, _)| gap < g) {
                best = Some((gap, dir));
            }
        };
        consider(c.0 - r - b.min.0, std::f64::consts::PI);
        consider(b.max.0 - c.0 - r, 0.0);
        consider(c.1 - r - b.min.1, -std::f64::consts::FRAC_PI_2);
        consider(b.max.1 - c.1 - r, std::f64::consts::FRAC_PI_2);
        for o in &self.sc.arena.obstacles {
            let q = geometry::closest_in_rect(c, o);
            let d = dist(c, q);
            if d < r + CONTACT_TOL {
                let dir = if d > 1e-12 {
                    (q.1 - c.1).atan2(q.0 - c.0)
                } else {
                    0.0
                };
                consider(d - r, dir);
            }
        }
        best.map(|(_, d)| d)
    }

    /// Advance physics over `[now_ms, now_ms + dt_ms)`: apply latched gripper commands, then
    /// drive (or the running `turn`), the turret servo, wall and obstacle contacts, robot-robot
    /// contacts, and carry held targets.
    pub fn step(&mut self, now_ms: u32, dt_ms: u32) {
        self.sense_epoch += 1;
        let dt = dt_ms as f64 / 1000.0;
        for i in 0..self.robots.len() {
            if now_ms >= self.robots[i].death_ms {
                self.robots[i].gripper_cmd = None;
                continue;
            }
            if let Some(cmd) = self.robots[i].gripper_cmd.take() {
                self.apply_gripper(i, cmd, now_ms);
            }
        }
        if self.targets_dirty {
            self.rebuild_target_grid();
        }
        let speed = self.sc.robots.speed;
        let turn_rate = self.sc.robots.turn_rate;
        let servo = self.sc.camera.servo_rate;
        for i in 0..self.robots.len() {
            if now_ms >= self.robots[i].death_ms {
                let r = &mut self.robots[i];
                r.bump_front = false;
                r.bump_rear = false;
                continue;
            }
            let (v, omega_dt) = {
                let r = &mut self.robots[i];
                let mut v = (r.drive.0 + r.drive.1) / 2.0 * speed;
                let mut rot = (r.drive.1 - r.drive.0) / 2.0 * turn_rate * dt;
                if let Some(op) = r.op.as_mut() {
                    // The part of this step before the op's end (the servo stops at the bound).
                    let left = op.end_ms.saturating_sub(now_ms).min(dt_ms) as f64 / 1000.0;
                    match &mut op.kind {
                        OpKind::Turn(rem) => {
                            v = 0.0;
                            let mut step = (turn_rate * dt).min(rem.abs());
                            // The op's last step completes the rotation: durations are whole
                            // milliseconds, so up to 1 ms of motion may be left over.
                            if last_step(now_ms, dt_ms, op.end_ms)
                                && rem.abs() - step <= turn_rate * 0.001
                            {
                                step = rem.abs();
                            }
                            rot = step * rem.signum();
                            *rem -= rot;
                        }
                        OpKind::AimTurret(goal) => {
                            let delta = *goal - r.turret;
                            let mut step = (servo * left).min(delta.abs());
                            if last_step(now_ms, dt_ms, op.end_ms)
                                && delta.abs() - step <= servo * 0.001
                            {
                                step = delta.abs();
                            }
                            r.turret += step * delta.signum();
                        }
                        _ => {}
                    }
                }
                (v, rot)
            };
            self.move_robot(i, v * dt, omega_dt);
        }
        self.rebuild_robot_grid();
        self.resolve_robot_contacts(now_ms);
        for i in 0..self.robots.len() {
            let r = &self.robots[i];
            if let Some(t) = r.holding {
                let front = self.front_point(i, 0.0);
                if let Some(t) = self.targets.get_mut(t) {
                    t.pos = front;
                }
            }
            if self.record_paths {
                let p = (r.pose.x, r.pose.y);
                if dist(p, r.last_path_point) >= PATH_STEP {
                    self.paths[i].push(p);
                    self.robots[i].last_path_point = p;
                }
            }
        }
        if std::mem::take(&mut self.sense_used) {
            self.refresh_sense();
        }
    }

    /// A point ahead of the robot's front edge by `extra` metres.
    pub(crate) fn front_point(&self, i: usize, extra: f64) -> (f64, f64) {
        let r = &self.robots[i];
        let d = self.sc.robots.radius + extra;
        (
            r.pose.x + d * r.pose.theta.cos(),
            r.pose.y + d * r.pose.theta.sin(),
        )
    }

    /// Move by `ds` along the mid-step heading after turning by `dtheta`; a translation that
    /// would enter a wall or obstacle stops at the contact, and the contact presses the bumper
    /// on that side.
    fn move_robot(&mut self, i: usize, ds: f64, dtheta: f64) {
        let old = self.robots[i].pose;
        let mid = old.theta + dtheta / 2.0;
        let theta = wrap(old.theta + dtheta);
        let from = (old.x, old.y);
        let to = (old.x + ds * mid.cos(), old.y + ds * mid.sin());
        let end = if ds != 0.0 && self.blocked(to, 0.0) {
            // Largest free fraction of the move, by bisection (the start is free or touching).
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            for _ in 0..20 {
                let m = (lo + hi) / 2.0;
                let p = (from.0 + (to.0 - from.0) * m, from.1 + (to.1 - from.1) * m);
                if self.blocked(p, 0.0) {
                    hi = m;
                } else {
                    lo = m;
                }
            }
            (from.0 + (to.0 - from.0) * lo, from.1 + (to.1 - from.1) * lo)
        } else {
            to
        };
        let moved = dist(from, end);
        let contact = self.contact_direction(end);
        let was_touching = self.robots[i].touching_wall;
        let r = &mut self.robots[i];
        r.pose = Pose {
            x: end.0,
            y: end.1,
            theta,
        };
        r.bump_front = false;
        r.bump_rear = false;
        r.touching_wall = contact.is_some();
        if let Some(dir) = contact {
            if wrap(dir - theta).cos() >= 0.0 {
                r.bump_front = true;
            } else {
                r.bump_rear = true;
            }
            if !was_touching {
                self.metrics.wall_contacts += 1;
            }
        }
        if let Some(d) = self.metrics.distance_m.get_mut(i) {
            *d += moved;
        }
    }

    /// Push overlapping robots apart (a dead robot does not move) and press their bumpers; a
    /// pair that starts touching counts one collision.
    fn resolve_robot_contacts(&mut self, now_ms: u32) {
        let r = self.sc.robots.radius;
        let reach = 2.0 * r + CONTACT_TOL;
        let mut pairs = std::mem::take(&mut self.scratch_contacts);
        pairs.clear();
        // Robots in the grid's cell order, not index order: the pairs are sorted below, so
        // the order only decides which cells are still in cache for the next query.
        let robots = &self.robots;
        for &i in self.robot_grid.items_by_cell() {
            let i = i as usize;
            let p = (robots[i].pose.x, robots[i].pose.y);
            self.robot_grid.for_each_near(p, reach, |j| {
                if j > i {
                    let q = (robots[j].pose.x, robots[j].pose.y);
                    if geometry::dist2(p, q) < reach * reach {
                        pairs.push((i as u32, j as u32));
                    }
                }
            });
        }
        pairs.sort_unstable();
        let mut max_push: f64 = 0.0;
        for &(a, b) in &pairs {
            let (a, b) = (a as usize, b as usize);
            let pa = (self.robots[a].pose.x, self.robots[a].pose.y);
            let pb = (self.robots[b].pose.x, self.robots[b].pose.y);
            let d = dist(pa, pb);
            // Direction from a to b (coincident centers: a fixed direction by index order).
            let (ux, uy) = if d > 1e-9 {
                ((pb.0 - pa.0) / d, (pb.1 - pa.1) / d)
            } else {
                (1.0, 0.0)
            };
            let overlap = 2.0 * r - d;
            if overlap > 0.0 {
                let a_alive = now_ms < self.robots[a].death_ms;
                let b_alive = now_ms < self.robots[b].death_ms;
                let (ka, kb) = match (a_alive, b_alive) {
                    (true, true) => (0.5, 0.5),
                    (true, false) => (1.0, 0.0),
                    (false, true) => (0.0, 1.0),
                    (false, false) => (0.0, 0.0),
                };
                self.push(a, (-ux * overlap * ka, -uy * overlap * ka));
                self.push(b, (ux * overlap * kb, uy * overlap * kb));
                max_push = max_push.max(overlap);
            }
            let dir_ab = uy.atan2(ux);
            for (k, dir) in [(a, dir_ab), (b, wrap(dir_ab + std::f64::consts::PI))] {
                let rk = &mut self.robots[k];
                if now_ms < rk.death_ms {
                    if wrap(dir - rk.pose.theta).cos() >= 0.0 {
                        rk.bump_front = true;
                    } else {
                        rk.bump_rear = true;
                    }
                }
            }
            if self.contacts.binary_search(&(a as u32, b as u32)).is_err() {
                self.metrics.collisions += 1;
                self.events
                    .push(WorldEvent::Collision { a, b, t_ms: now_ms });
            }
        }
        std::mem::swap(&mut self.contacts, &mut pairs);
        self.scratch_contacts = pairs;
        // A robot in several contacts moves by at most the sum of its pushes; bound that by
        // the largest push times the most discs that fit around one (6).
        self.robot_grid.add_slack(max_push * 6.0);
    }

    /// Displace a robot, keeping it out of walls and obstacles (a push into one is cut short).
    fn push(&mut self, i: usize, d: (f64, f64)) {
        if d.0 == 0.0 && d.1 == 0.0 {
            return;
        }
        let p = (self.robots[i].pose.x, self.robots[i].pose.y);
        let q = (p.0 + d.0, p.1 + d.1);
        let end = if self.blocked(q, 0.0) {
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            for _ in 0..12 {
                let m = (lo + hi) / 2.0;
                if self.blocked((p.0 + d.0 * m, p.1 + d.1 * m), 0.0) {
                    hi = m;
                } else {
                    lo = m;
                }
            }
            (p.0 + d.0 * lo, p.1 + d.1 * lo)
        } else {
            q
        };
        self.robots[i].pose.x = end.0;
        self.robots[i].pose.y = end.1;
    }

    fn apply_gripper(&mut self, i: usize, close: bool, now_ms: u32) {
        if close {
            if !self.robots[i].gripper_closed && self.robots[i].holding.is_none() {
                if let Some(t) = self.target_in_jaws(i) {
                    // No re-bucketing: every target-grid query skips targets that are not
                    // free, so a held target may stay listed where it was grabbed.
                    self.targets[t].state = TargetState::Held(i);
                    if let Some(k) = self.target_grid.slot_of(t) {
                        if let Some(slot) = self.target_slots.get_mut(k) {
                            slot.free = false;
                        }
                    }
                    self.robots[i].holding = Some(t);
                    self.metrics.grabs += 1;
                    if let Some(at) = self.robots[i].last_return_ms.take() {
                        self.metrics.drop_to_grab_ms.push(now_ms.saturating_sub(at));
                    }
                    self.events.push(WorldEvent::Grab {
                        robot: i,
                        target: t,
                        t_ms: now_ms,
                    });
                }
            }
            self.robots[i].gripper_closed = true;
        } else {
            self.robots[i].gripper_closed = false;
            if let Some(t) = self.robots[i].holding.take() {
                let p = self.front_point(i, 0.05);
                self.metrics.drops += 1;
                self.events.push(WorldEvent::Drop {
                    robot: i,
                    target: t,
                    t_ms: now_ms,
                });
                let at_home = self.in_drop_off_zone(p);
                if let Some(tg) = self.targets.get_mut(t) {
                    tg.pos = p;
                    if at_home {
                        tg.state = TargetState::Returned(now_ms);
                        if let Some(slot) = self.metrics.return_times_ms.get_mut(t) {
                            *slot = Some(now_ms);
                        }
                        if let Some(slot) = self.metrics.returned_by.get_mut(t) {
                            *slot = Some(i);
                        }
                        self.robots[i].last_return_ms = Some(now_ms);
                        self.events.push(WorldEvent::Returned {
                            target: t,
                            robot: i,
                            t_ms: now_ms,
                        });
                    } else {
                        // Free again at a new place: only now must the grid list it there.
                        tg.state = TargetState::Free;
                        self.targets_dirty = true;
                    }
                }
            }
        }
    }
}

/// Whether the step `[now, now + dt)` reaches an op's end.
fn last_step(now_ms: u32, dt_ms: u32, end_ms: u32) -> bool {
    now_ms.saturating_add(dt_ms) >= end_ms
}
