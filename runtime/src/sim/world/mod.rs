//! The world's state: robots (skid-steer discs with bumpers, gripper, beacon and a camera
//! turret), targets, the per-robot random streams, events, and the constructor and accessors.
//! Sensors and ops read it through [`super::bind::SimPort`]; [`World::step`] advances it.
//!
//! The behavior is split along its seams: [`physics`] (driving, contacts, the gripper, the
//! step), [`sensing`] (IR sectors, jaws, line of sight, dropout), [`camera`] (landmarks,
//! localization, homing, beacons), [`placement`] (where targets and robots start, and the
//! spatial grids) and [`metrics`] (what a run reports).
//!
//! Knows the scenario and geometry; must not know the IR's instructions or the interpreter
//! (programs reach it only through `RobotPort`).

mod camera;
mod metrics;
mod physics;
mod placement;
mod range;
mod sensing;
#[cfg(test)]
mod tests;

pub use metrics::Metrics;
use placement::{place_robots, place_targets};

use super::geometry::Pose;
use super::grid::Grid;
use super::localize::{self, LandmarkFrame};
use super::scenario::{HomeZones, Layout, Scenario};
use mindart_lang::ir::OpId;
use rand::SeedableRng;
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

    /// The centres of the drop-off zones (`home.zones`): the home disc, or its copies in
    /// front of each landmark (moved by the landmark's offset from landmark 2).
    pub fn drop_off_zones(&self) -> Vec<(f64, f64)> {
        let h = self.sc.home.position;
        match self.sc.home.zones {
            HomeZones::One => vec![h],
            HomeZones::Landmarks => self
                .landmarks
                .iter()
                .map(|l| {
                    (
                        h.0 + l.0 - self.landmarks[1].0,
                        h.1 + l.1 - self.landmarks[1].1,
                    )
                })
                .collect(),
        }
    }

    /// Whether a target dropped at `p` is home (D-sim-7: within `home.radius` of a zone).
    pub(crate) fn in_drop_off_zone(&self, p: (f64, f64)) -> bool {
        let r = self.sc.home.radius;
        self.drop_off_zones()
            .into_iter()
            .any(|z| super::geometry::dist(p, z) <= r)
    }

    pub fn drain_events(&mut self) -> Vec<WorldEvent> {
        std::mem::take(&mut self.events)
    }

    /// Record each robot's path (on by default; large runs may turn it off).
    pub fn set_path_recording(&mut self, on: bool) {
        self.record_paths = on;
    }

    /// The recorded paths, one per robot (points at least 5 cm apart).
    pub fn paths(&self) -> &[Vec<(f64, f64)>] {
        &self.paths
    }
}
