//! The world's state and physics: robots (skid-steer discs with bumpers, gripper, beacon and a
//! camera turret), targets, contacts, drops at home, events and metrics. Sensors and ops read
//! it through [`super::bind::SimPort`]; [`World::step`] advances it.
//!
//! Knows the scenario and geometry; must not know the IR's instructions or the interpreter
//! (programs reach it only through `RobotPort`).

use super::geometry::{self, dist, wrap, Pose};
use super::grid::Grid;
use super::homing;
use super::localize::{self, LandmarkFrame};
use super::scenario::{Layout, OccluderShape, Rect, Scenario, StartPlacement};
use mindart_lang::ir::OpId;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Contact tolerance: within this gap a robot touches a wall, an obstacle or another robot.
pub(crate) const CONTACT_TOL: f64 = 0.005;

/// Random streams of one robot (rule: every stream is seeded from (seed, robot, stream)).
#[derive(Clone, Copy)]
#[repr(u64)]
enum Stream {
    Layout = 1,
    Start = 2,
    Camera = 3,
    Dropout = 4,
    Program = 5,
}

/// SplitMix64 finalizer: spreads (seed, robot, stream) over the ChaCha seed space.
fn mix(seed: u64, robot: u64, stream: Stream) -> u64 {
    let mut z = seed
        ^ robot.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (stream as u64).wrapping_mul(0xD1B5_4A32_D192_ED69);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

pub(crate) fn rng_for(seed: u64, robot: u64, stream: u64) -> ChaCha8Rng {
    let s = match stream {
        1 => Stream::Layout,
        2 => Stream::Start,
        3 => Stream::Camera,
        4 => Stream::Dropout,
        _ => Stream::Program,
    };
    ChaCha8Rng::seed_from_u64(mix(seed, robot, s))
}

/// Something that happened, with its time (the start of the step or the op's end).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum WorldEvent {
    Grab {
        robot: usize,
        target: usize,
        t_ms: u32,
    },
    Drop {
        robot: usize,
        target: usize,
        t_ms: u32,
    },
    Returned {
        target: usize,
        robot: usize,
        t_ms: u32,
    },
    /// Robot-robot contact: one per contact episode (interference).
    Collision { a: usize, b: usize, t_ms: u32 },
    /// A `localize` ended: the fix (world frame) if any, and the robot's true pose then.
    Localized {
        robot: usize,
        ok: bool,
        estimate: Option<(f64, f64, f64)>,
        truth: (f64, f64, f64),
        t_ms: u32,
    },
    /// A fault lost a sensor read or a camera op (`faults.sensor_dropout`); `what` names it.
    Dropout {
        robot: usize,
        what: &'static str,
        t_ms: u32,
    },
}

/// What `mindartc run` reports (the paper's Tables 1 and 2 and more).
#[derive(Clone, Debug, PartialEq, Default, Serialize)]
pub struct Metrics {
    /// Per target: when it was returned home, if it was.
    pub return_times_ms: Vec<Option<u32>>,
    /// Per target: which robot returned it.
    pub returned_by: Vec<Option<usize>>,
    pub grabs: u32,
    pub drops: u32,
    /// Robot-robot contact episodes.
    pub collisions: u32,
    /// Contacts with walls or obstacles (episodes per robot).
    pub wall_contacts: u32,
    /// Metres driven, per robot.
    pub distance_m: Vec<f64>,
    pub localizations_attempted: u32,
    pub localizations_succeeded: u32,
    /// Every interval from a robot's return of a target to its next grab (Table 2).
    pub drop_to_grab_ms: Vec<u32>,
}

impl Metrics {
    /// Time of the last return, when every target is home (Table 1); `None` otherwise.
    pub fn last_return_ms(&self) -> Option<u32> {
        if self.return_times_ms.iter().all(|t| t.is_some()) {
            self.return_times_ms.iter().flatten().copied().max()
        } else {
            None
        }
    }
    /// Time of the latest return so far.
    pub fn latest_return_ms(&self) -> Option<u32> {
        self.return_times_ms.iter().flatten().copied().max()
    }
    pub fn returned(&self) -> usize {
        self.return_times_ms.iter().filter(|t| t.is_some()).count()
    }
    /// Mean time from a return to the same robot's next grab, in seconds (Table 2).
    pub fn mean_drop_to_grab_s(&self) -> Option<f64> {
        if self.drop_to_grab_ms.is_empty() {
            None
        } else {
            let sum: f64 = self.drop_to_grab_ms.iter().map(|&m| m as f64).sum();
            Some(sum / self.drop_to_grab_ms.len() as f64 / 1000.0)
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum TargetState {
    Free,
    Held(usize),
    Returned(u32),
}

#[derive(Clone, Debug)]
pub(crate) struct Target {
    pub pos: (f64, f64),
    pub state: TargetState,
}

/// A target as the target grid lists it, kept in the grid's slot order: what sensing reads,
/// cell by cell, without reaching into `World::targets` at each target's own index.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TargetSlot {
    pos: (f64, f64),
    /// Free: not held since the grid was last rebuilt (a grab clears it; a drop away from
    /// home rebuilds).
    free: bool,
}

/// The op a robot is running.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum OpKind {
    Localize,
    FindBeacon,
    SightLandmark(u8),
    LandmarkSize(u8),
    HomeDirection,
    /// Turret goal (relative to heading).
    AimTurret(f64),
    /// Rotation still to do (signed).
    Turn(f64),
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct ActiveOp {
    pub id: OpId,
    pub kind: OpKind,
    pub end_ms: u32,
}

#[derive(Clone, Debug)]
pub(crate) struct Robot {
    pub pose: Pose,
    /// Latched track powers, each in [-1, 1].
    pub drive: (f64, f64),
    pub gripper_closed: bool,
    /// A gripper command latched this tick, applied by the next step.
    pub gripper_cmd: Option<bool>,
    pub holding: Option<usize>,
    pub beacon: bool,
    /// Turret angle relative to the heading.
    pub turret: f64,
    pub bump_front: bool,
    pub bump_rear: bool,
    pub touching_wall: bool,
    pub op: Option<ActiveOp>,
    pub death_ms: u32,
    pub last_return_ms: Option<u32>,
    pub last_path_point: (f64, f64),
}

/// A robot's random streams, kept apart from [`Robot`] so the physics loop does not stride
/// over their buffers.
#[derive(Clone, Debug)]
pub(crate) struct RobotRng {
    pub camera: ChaCha8Rng,
    pub dropout: ChaCha8Rng,
    pub program: ChaCha8Rng,
}

/// What one robot's target sensors (three IR sectors and the jaws) read, answered from one
/// grid query and kept until the world next changes: the interpreter reads each of them at
/// least once per tick, and four queries over the same cells would find the same targets.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct TargetSense {
    /// The world's epoch this reading belongs to (0: never read).
    epoch: u64,
    pub ir_front: bool,
    pub ir_left: bool,
    pub ir_right: bool,
    pub in_jaws: bool,
}

/// The simulated MinDART world.
pub struct World {
    pub(crate) sc: Scenario,
    pub(crate) frame: LandmarkFrame,
    /// World positions of landmarks 1, 2, 3.
    pub(crate) landmarks: [(f64, f64); 3],
    /// Compass bearings from home to the landmarks: the homing snapshot.
    pub(crate) home_snapshot: [f64; 3],
    pub(crate) robots: Vec<Robot>,
    pub(crate) rngs: Vec<RobotRng>,
    pub(crate) targets: Vec<Target>,
    pub(crate) robot_grid: Grid,
    pub(crate) target_grid: Grid,
    /// Parallel to `target_grid.items_by_cell()`; refreshed by every target-grid rebuild.
    target_slots: Vec<TargetSlot>,
    pub(crate) targets_dirty: bool,
    /// Bumped whenever robots or targets may have moved; a [`TargetSense`] from an older epoch
    /// is stale.
    sense_epoch: u64,
    sense: Vec<TargetSense>,
    /// Some program read its target sensors since the last step: the next step refreshes
    /// every robot's [`TargetSense`] at once (see [`World::refresh_sense`]).
    sense_used: bool,
    /// Robot pairs in contact at the end of the last step, sorted.
    contacts: Vec<(u32, u32)>,
    scratch_contacts: Vec<(u32, u32)>,
    pub(crate) events: Vec<WorldEvent>,
    pub(crate) metrics: Metrics,
    record_paths: bool,
    paths: Vec<Vec<(f64, f64)>>,
    layout: Layout,
}

/// Minimum spacing between recorded path points.
const PATH_STEP: f64 = 0.05;

impl World {
    /// A world for `robots` robots (overriding `robots.count`) with targets laid out by
    /// `layout`, everything random drawn from `seed`.
    pub fn new(scenario: &Scenario, robots: usize, layout: Layout, seed: u64) -> World {
        let sc = scenario.clone();
        let n = robots.max(1);
        let bounds = sc.arena.bounds();
        let frame = LandmarkFrame::of(&sc.landmarks);
        let landmarks = localize::landmark_positions(&sc.landmarks);
        let mut home_snapshot = [0.0; 3];
        for (s, l) in home_snapshot.iter_mut().zip(&landmarks) {
            *s = (l.1 - sc.home.position.1).atan2(l.0 - sc.home.position.0);
        }
        // Targets get about 16 cells per robot: the scaled arenas give each robot 16 m², so
        // target cells stay near 1 m at any team size and an IR query visits the same area at
        // 10,000 robots as at 100. The robot grid is rebuilt every step, at a cost that grows
        // with its cells, and holds a robot per 16 m²: 4 cells per robot are enough there.
        let size = (sc.arena.width, sc.arena.height);
        let robot_grid = Grid::new(bounds.min, size, 1.0, (4 * n).max(256));
        let target_grid = Grid::new(bounds.min, size, 1.0, (16 * n).max(256));

        let targets = place_targets(&sc, layout, seed);
        let poses = place_robots(&sc, n, seed);
        let robots: Vec<Robot> = poses
            .into_iter()
            .enumerate()
            .map(|(i, pose)| Robot {
                pose,
                drive: (0.0, 0.0),
                gripper_closed: false,
                gripper_cmd: None,
                holding: None,
                beacon: false,
                turret: 0.0,
                bump_front: false,
                bump_rear: false,
                touching_wall: false,
                op: None,
                death_ms: sc
                    .faults
                    .deaths
                    .iter()
                    .filter(|d| d.robot == i)
                    .map(|d| d.at_ms)
                    .min()
                    .unwrap_or(u32::MAX),
                last_return_ms: None,
                last_path_point: (pose.x, pose.y),
            })
            .collect();
        let rngs = (0..robots.len() as u64)
            .map(|i| RobotRng {
                camera: rng_for(seed, i, Stream::Camera as u64),
                dropout: rng_for(seed, i, Stream::Dropout as u64),
                program: rng_for(seed, i, Stream::Program as u64),
            })
            .collect();
        let metrics = Metrics {
            return_times_ms: vec![None; targets.len()],
            returned_by: vec![None; targets.len()],
            distance_m: vec![0.0; n],
            ..Metrics::default()
        };
        let paths = robots.iter().map(|r| vec![(r.pose.x, r.pose.y)]).collect();
        let mut w = World {
            sc,
            frame,
            landmarks,
            home_snapshot,
            robots,
            rngs,
            targets,
            robot_grid,
            target_grid,
            target_slots: Vec::new(),
            targets_dirty: true,
            sense_epoch: 1,
            sense: vec![TargetSense::default(); n],
            sense_used: false,
            contacts: Vec::new(),
            scratch_contacts: Vec::new(),
            events: Vec::new(),
            metrics,
            record_paths: true,
            paths,
            layout,
        };
        w.rebuild_robot_grid();
        w.rebuild_target_grid();
        w
    }

    pub fn scenario(&self) -> &Scenario {
        &self.sc
    }

    pub fn layout(&self) -> Layout {
        self.layout
    }

    pub fn robots(&self) -> usize {
        self.robots.len()
    }

    pub fn is_alive(&self, robot: usize, now_ms: u32) -> bool {
        self.robots.get(robot).is_some_and(|r| now_ms < r.death_ms)
    }

    /// A hint that robot `robot`'s program ticks soon: asks the caches for its body and its
    /// cached target sensing. Changes nothing.
    pub(crate) fn prefetch_robot(&self, robot: usize) {
        if let Some(r) = self.robots.get(robot) {
            crate::prefetch::prefetch_slice(std::slice::from_ref(r));
        }
        if let Some(s) = self.sense.get(robot) {
            crate::prefetch::prefetch_ref(s);
        }
    }

    /// `(x, y, theta)` in the world frame.
    pub fn robot_pose(&self, robot: usize) -> (f64, f64, f64) {
        self.robots
            .get(robot)
            .map_or((0.0, 0.0, 0.0), |r| (r.pose.x, r.pose.y, r.pose.theta))
    }

    /// The turret angle relative to the heading.
    pub fn turret_angle(&self, robot: usize) -> f64 {
        self.robots.get(robot).map_or(0.0, |r| r.turret)
    }

    /// Targets: position and whether it has been returned.
    pub fn targets(&self) -> Vec<((f64, f64), bool)> {
        self.targets
            .iter()
            .map(|t| (t.pos, matches!(t.state, TargetState::Returned(_))))
            .collect()
    }

    /// The world positions of landmarks 1, 2, 3.
    pub fn landmark_positions(&self) -> [(f64, f64); 3] {
        self.landmarks
    }

    pub fn drain_events(&mut self) -> Vec<WorldEvent> {
        std::mem::take(&mut self.events)
    }

    pub fn metrics(&self) -> &Metrics {
        &self.metrics
    }

    pub fn all_returned(&self) -> bool {
        // A scenario without targets (a patrol, a coverage run) is never "all home": it runs
        // to the cap, not zero seconds.
        !self.targets.is_empty()
            && self
                .targets
                .iter()
                .all(|t| matches!(t.state, TargetState::Returned(_)))
    }

    /// Record each robot's path (on by default; large runs may turn it off).
    pub fn set_path_recording(&mut self, on: bool) {
        self.record_paths = on;
    }

    /// The recorded paths, one per robot (points at least 5 cm apart).
    pub fn paths(&self) -> &[Vec<(f64, f64)>] {
        &self.paths
    }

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

    /// Every robot's [`TargetSense`] for the epoch just begun, robots taken in the robot
    /// grid's cell order. The same values the lazy path would compute (the sense is a function
    /// of the world between two steps, and nothing between two steps moves a robot or a
    /// target without bumping the epoch); the point is the order: neighbors in the grid query
    /// neighboring target cells, so a team of thousands finds those cells and targets in
    /// cache instead of missing on each robot's in index order.
    fn refresh_sense(&mut self) {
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
                let home = self.sc.home.position;
                if let Some(tg) = self.targets.get_mut(t) {
                    tg.pos = p;
                    if dist(p, home) <= self.sc.home.radius {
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

/// Whether the step `[now, now + dt)` reaches an op's end.
fn last_step(now_ms: u32, dt_ms: u32, end_ms: u32) -> bool {
    now_ms.saturating_add(dt_ms) >= end_ms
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

fn place_targets(sc: &Scenario, layout: Layout, seed: u64) -> Vec<Target> {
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

fn place_robots(sc: &Scenario, n: usize, seed: u64) -> Vec<Pose> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The target sensors by scanning every target (no grid, no cache).
    fn brute_sense(w: &World, i: usize) -> (bool, bool, bool, bool) {
        let r = &w.robots[i];
        let p = (r.pose.x, r.pose.y);
        let ir = &w.sc.ir;
        let ir_d = w.sc.robots.radius + ir.range;
        let jaw_d = w.sc.robots.radius + w.sc.gripper.reach;
        let mut s = (false, false, false, false);
        for tg in w.targets.iter().filter(|t| t.state == TargetState::Free) {
            let d = dist(p, tg.pos);
            let rel = wrap((tg.pos.1 - p.1).atan2(tg.pos.0 - p.0) - r.pose.theta);
            let inside = |lo: f64, hi: f64| d <= ir_d && rel >= lo && rel <= hi;
            s.0 |= inside(-ir.front_half_angle, ir.front_half_angle);
            s.1 |= inside(ir.side_min, ir.side_max);
            s.2 |= inside(-ir.side_max, -ir.side_min);
            s.3 |= d <= jaw_d && rel.abs() <= w.sc.gripper.half_angle;
        }
        s
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// The cached one-query sensing reads what the four separate queries read and what a
        /// scan of every free target reads (grabs leave held targets listed in the grid), and
        /// a moved robot or target is seen afresh (the cache never outlives a change).
        #[test]
        fn target_sense_agrees_with_the_separate_queries(
            seed in 0u64..1_000,
            moves in proptest::collection::vec((0.0f64..8.0, 0.0f64..8.0, -3.2f64..3.2), 1..12),
        ) {
            let sc = Scenario::default_scenario();
            let mut w = World::new(&sc, 4, Layout::Clumped, seed);
            let ir = w.sc.ir.clone();
            let (f, lo, hi) = (ir.front_half_angle, ir.side_min, ir.side_max);
            for (k, &(x, y, th)) in moves.iter().enumerate() {
                let i = k % w.robots();
                let b = w.sc.arena.bounds();
                w.place_robot(i, b.min.0 + x, b.min.1 + y, th);
                if k % 3 == 0 {
                    let t = k % w.targets.len().max(1);
                    // Put a target just ahead, so the jaws and sectors see something.
                    let p = w.front_point(i, 0.03 * (k % 4) as f64);
                    w.place_target(t, p.0, p.1);
                }
                if k % 4 == 1 {
                    w.robots[i].gripper_cmd = Some(k % 8 == 1);
                }
                for j in 0..w.robots() {
                    let s = w.target_sense(j);
                    prop_assert_eq!((s.ir_front, s.ir_left, s.ir_right, s.in_jaws), brute_sense(&w, j));
                    prop_assert_eq!(s.ir_front, w.ir_sees(j, -f, f));
                    prop_assert_eq!(s.ir_left, w.ir_sees(j, lo, hi));
                    prop_assert_eq!(s.ir_right, w.ir_sees(j, -hi, -lo));
                    prop_assert_eq!(s.in_jaws, w.target_in_jaws(j).is_some());
                }
                w.step(k as u32 * 100, 100);
            }
        }
    }

    /// A grab leaves the target grid as it was, yet the grabbed target is no longer sensed; a
    /// drop away from home lists it again where it fell, and the sensors see it there.
    #[test]
    fn grab_and_drop_keep_the_sensors_exact() {
        let sc = Scenario::default_scenario();
        let mut w = World::new(&sc, 2, Layout::Uniform, 7);
        let b = w.sc.arena.bounds();
        let (cx, cy) = ((b.min.0 + b.max.0) / 2.0, (b.min.1 + b.max.1) / 2.0);
        // The arena's middle is away from home: the assertion on the dropped target's state
        // checks that the drop leaves it free rather than returned.
        w.place_robot(0, cx, cy, 0.0);
        w.place_robot(1, cx + 2.0, cy + 2.0, std::f64::consts::PI);
        let p = w.front_point(0, 0.02);
        w.place_target(0, p.0, p.1);
        assert!(w.target_sense(0).in_jaws);
        assert!(w.target_sense(0).ir_front);
        w.robots[0].gripper_cmd = Some(true);
        w.step(0, 100);
        assert_eq!(w.targets[0].state, TargetState::Held(0));
        assert!(!w.targets_dirty, "a grab must not force a rebuild");
        let s = w.target_sense(0);
        assert_eq!(
            (s.ir_front, s.ir_left, s.ir_right, s.in_jaws),
            brute_sense(&w, 0)
        );
        assert!(!s.in_jaws);
        w.place_robot(0, cx + 1.0, cy + 2.0, 0.0);
        w.robots[0].gripper_cmd = Some(false);
        w.step(100, 100);
        assert_eq!(w.targets[0].state, TargetState::Free);
        // The dropped target lies just ahead of robot 0, which must see it again.
        for i in 0..2 {
            let s = w.target_sense(i);
            assert_eq!(
                (s.ir_front, s.ir_left, s.ir_right, s.in_jaws),
                brute_sense(&w, i)
            );
        }
        assert!(w.target_sense(0).ir_front);
    }
}
