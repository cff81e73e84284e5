//! The scenario: every figure of the simulated world, read from TOML (the embedded
//! `scenarios/default.toml`, a user's file laid over it, and `key=value` overrides), checked,
//! and converted to SI `f64`s. A bad scenario gets a [`ScenarioError`] that points into the
//! TOML: line, column, key path and a hint.
//!
//! Owns the TOML shape and its validation; must not know the world's state, robots' programs
//! or the IR.
//!
//! Split along its seams: [`raw`] is the TOML shape, [`locate`] turns byte offsets into line,
//! column and key path, [`layered`] reads a key from the user's file or the default, one
//! builder per section ([`arena`], [`sections`] for home, landmarks, targets, robots and the
//! sensors, [`faults`]) and [`consistency`] for the rules across keys.

mod arena;
mod consistency;
mod faults;
mod layered;
mod locate;
mod raw;
mod sections;

use layered::Layered;
use locate::{parse_raw, Src};
use std::fmt;

/// The embedded default scenario.
pub const DEFAULT_TOML: &str = include_str!("../../../scenarios/default.toml");

/// How the targets are placed (the paper's "uniform" and "non-uniform").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Layout {
    /// Random positions over the arena, away from walls, obstacles and home.
    Uniform,
    /// One cache: every target within `cache_radius` of a random center.
    Clumped,
}

impl Layout {
    pub fn parse(s: &str) -> Option<Layout> {
        match s {
            "uniform" => Some(Layout::Uniform),
            "clumped" | "non-uniform" => Some(Layout::Clumped),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Layout::Uniform => "uniform",
            Layout::Clumped => "clumped",
        }
    }
}

/// Where robots start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StartPlacement {
    /// A compact grid centered on `start_position`, all facing `start_heading` (the paper's
    /// "fixed location").
    Home,
    /// Random free positions and headings over the arena (large teams, benchmarks).
    Scattered,
}

/// An axis-aligned rectangle: `min` and `max` corners.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    pub min: (f64, f64),
    pub max: (f64, f64),
}

impl Rect {
    pub fn contains(&self, p: (f64, f64)) -> bool {
        p.0 >= self.min.0 && p.0 <= self.max.0 && p.1 >= self.min.1 && p.1 <= self.max.1
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Arena {
    pub origin: (f64, f64),
    pub width: f64,
    pub height: f64,
    pub obstacles: Vec<Rect>,
}

impl Arena {
    pub fn bounds(&self) -> Rect {
        Rect {
            min: self.origin,
            max: (self.origin.0 + self.width, self.origin.1 + self.height),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Home {
    pub position: (f64, f64),
    pub radius: f64,
    /// Where a drop counts as a return: the one home disc, or a disc of the same radius in
    /// front of each of the three landmarks (the paper: "one of three drop-off zones").
    pub zones: HomeZones,
}

/// `home.zones`: `"one"` (the disc at `home.position`) or `"landmarks"` (that disc and its
/// copies moved by each landmark's offset from landmark 2, so each sits in front of its own).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HomeZones {
    One,
    Landmarks,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Landmarks {
    /// Landmark 2, the origin of the localization frame.
    pub position: (f64, f64),
    /// World direction of the landmarks' normal (into the arena): the localization frame's +x.
    pub facing: f64,
    pub l1: f64,
    pub l2: f64,
    /// Color indices (`mindart_lang::types::color_index`) of landmarks 1, 2, 3.
    pub colors: [u8; 3],
    pub height: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Targets {
    pub count: usize,
    pub layout: Layout,
    pub wall_clearance: f64,
    pub home_clearance: f64,
    pub separation: f64,
    pub cache_radius: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Robots {
    pub count: usize,
    pub radius: f64,
    pub speed: f64,
    pub turn_rate: f64,
    pub start: StartPlacement,
    pub start_position: (f64, f64),
    pub start_heading: f64,
    pub start_spacing: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Ir {
    pub range: f64,
    pub front_half_angle: f64,
    pub side_min: f64,
    pub side_max: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Gripper {
    pub reach: f64,
    pub half_angle: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Beacon {
    pub range: f64,
}

/// The range sensor (`sonar: real`, D-sim-22): how far it sees.
#[derive(Clone, Debug, PartialEq)]
pub struct Sonar {
    pub range: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub fov: f64,
    pub vertical_fov: f64,
    pub servo_rate: f64,
    pub turret_limit: f64,
    pub max_oblique: f64,
    pub min_view_distance: f64,
    pub max_view_distance: f64,
    pub bearing_sigma: f64,
}

/// A robot that dies at a given time.
#[derive(Clone, Debug, PartialEq)]
pub struct Death {
    pub robot: usize,
    pub at_ms: u32,
}

#[derive(Clone, Debug, PartialEq)]
pub enum OccluderShape {
    Disc { center: (f64, f64), radius: f64 },
    Segment { a: (f64, f64), b: (f64, f64) },
}

/// A spectator: blocks the camera's line of sight while active, `[from_ms, until_ms)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Occluder {
    pub shape: OccluderShape,
    pub from_ms: u32,
    pub until_ms: u32,
}

impl Occluder {
    pub fn active(&self, now_ms: u32) -> bool {
        now_ms >= self.from_ms && now_ms < self.until_ms
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Faults {
    pub sensor_dropout: f64,
    pub deaths: Vec<Death>,
    pub occluders: Vec<Occluder>,
}

/// A checked scenario, in SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub arena: Arena,
    pub home: Home,
    pub landmarks: Landmarks,
    pub targets: Targets,
    pub robots: Robots,
    pub ir: Ir,
    pub gripper: Gripper,
    pub beacon: Beacon,
    pub sonar: Sonar,
    pub camera: Camera,
    pub faults: Faults,
    /// The user's keys as written, so `set` can re-check the whole scenario.
    user: toml::Table,
    /// Where each death's `robot` is written (file, line, column), for [`Scenario::check_team`].
    death_locs: Vec<(String, u32, u32)>,
}

/// A scenario that cannot be used: where (line and column into the TOML, 1-based, or none for a
/// `--set` override), which key, what is wrong and how to fix it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScenarioError {
    /// The file name (or `--set`).
    pub file: String,
    pub message: String,
    pub line: Option<u32>,
    pub column: Option<u32>,
    /// Dotted key path, e.g. `robots.speed` (best effort for syntax errors).
    pub key: String,
    pub hint: Option<String>,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "error: {}", self.file)?;
        if let (Some(l), Some(c)) = (self.line, self.column) {
            write!(f, ":{l}:{c}")?;
        }
        f.write_str(": ")?;
        if !self.key.is_empty() {
            write!(f, "{}: ", self.key)?;
        }
        f.write_str(&self.message)?;
        if let Some(h) = &self.hint {
            write!(f, " (help: {h})")?;
        }
        Ok(())
    }
}

impl std::error::Error for ScenarioError {}

/// `--set` keys without a section that name scenario keys: `robots` is `robots.count`,
/// `layout` is `targets.layout`.
pub const SET_ALIASES: [&str; 2] = ["robots", "layout"];

/// The largest team a scenario, `run --robots` or a plan may ask for (docs/spec.md, resource
/// limits); checked before anything is allocated for the team.
pub const MAX_ROBOTS: usize = 1_000_000;
/// The most targets an arena may hold.
pub const MAX_TARGETS: usize = 10_000;
/// The longest side of an arena, in metres (10 km).
pub const MAX_ARENA_SIDE_M: f64 = 10_000.0;
/// The fastest a robot may drive, in m/s.
pub const MAX_SPEED_M_S: f64 = 100.0;
/// The fastest a robot may turn, in rad/s (3,600 deg/s, ten turns a second).
pub const MAX_TURN_RATE_RAD_S: f64 = 20.0 * std::f64::consts::PI;
impl Scenario {
    /// The embedded default scenario (`runtime/scenarios/default.toml`).
    pub fn default_scenario() -> Scenario {
        // The embedded text is a constant of this crate, checked by the test suite.
        Self::from_toml_str("default.toml", DEFAULT_TOML)
            .expect("the embedded default scenario is valid")
    }

    /// A user's scenario laid over the default: keys it omits keep the default's values.
    pub fn from_toml_str(name: &str, text: &str) -> Result<Scenario, ScenarioError> {
        let user = parse_raw(name, text)?;
        let base = parse_raw("default.toml", DEFAULT_TOML)?;
        let table: toml::Table = toml::from_str(text).map_err(|e| ScenarioError {
            file: name.to_string(),
            message: e.message().to_string(),
            line: None,
            column: None,
            key: String::new(),
            hint: None,
        })?;
        build(&user, &base, table)
    }

    /// Override one figure, `key=value` style (`--set`): `arena.width`, `robots.speed` ... and
    /// the aliases `robots` (`robots.count`) and `layout` (`targets.layout`). The value is TOML
    /// (`4`, `0.05`, `"0.3m"`, `[]`) or, when it is not, a bare string (`0.3m`, `clumped`). The
    /// whole scenario is checked again; on error `self` is unchanged.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), ScenarioError> {
        self.set_all(&[(key, value)])
    }

    /// Several overrides at once, checked together (so keys that must agree, like a moved
    /// arena and its landmarks, can change in one go). On error `self` is unchanged.
    pub fn set_all(&mut self, pairs: &[(&str, &str)]) -> Result<(), ScenarioError> {
        let set_error = |key: &str, message: String, hint: Option<String>| ScenarioError {
            file: "--set".into(),
            message,
            line: None,
            column: None,
            key: key.to_string(),
            hint,
        };
        let mut table = self.user.clone();
        for &(key, value) in pairs {
            let key = key.trim();
            let path: Vec<&str> = match key {
                "robots" => vec!["robots", "count"],
                "layout" => vec!["targets", "layout"],
                k => k.split('.').collect(),
            };
            if path.len() != 2 || path.iter().any(|p| p.is_empty()) {
                return Err(set_error(
                    key,
                    "expected a key of the form section.key".into(),
                    Some("e.g. --set arena.width=10m, --set robots=4, --set layout=clumped".into()),
                ));
            }
            if value.contains(['\n', '\r']) {
                return Err(set_error(
                    key,
                    "a value is one line".into(),
                    Some("give each key its own --set".into()),
                ));
            }
            let parsed: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
                Ok(mut t) => t
                    .remove("v")
                    .unwrap_or_else(|| toml::Value::String(value.into())),
                Err(_) => toml::Value::String(value.trim().to_string()),
            };
            if parsed.is_table() {
                return Err(set_error(
                    key,
                    "a value, not a table".into(),
                    Some("set one key at a time, e.g. --set arena.width=10m".into()),
                ));
            }
            let section = table
                .entry(path[0].to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            match section {
                toml::Value::Table(t) => {
                    t.insert(path[1].to_string(), parsed);
                }
                _ => {
                    return Err(set_error(
                        key,
                        format!("`{}` is not a table", path[0]),
                        None,
                    ))
                }
            }
        }
        let first = pairs.first().map_or("", |p| p.0.trim());
        let text = toml::to_string(&table)
            .map_err(|e| set_error(first, format!("cannot write the override: {e}"), None))?;
        let name = self.name.clone();
        let s = Self::from_toml_str(&name, &text).map_err(|e| {
            // With one override, name it as written (an alias stays an alias).
            let key = if pairs.len() == 1 || e.key.is_empty() {
                first.to_string()
            } else {
                e.key.clone()
            };
            ScenarioError {
                file: "--set".into(),
                line: None,
                column: None,
                key,
                ..e
            }
        })?;
        *self = s;
        Ok(())
    }

    /// A copy for `robots` robots with the arena (origin, size, obstacle layout, landmark
    /// position, home and start) scaled by `sqrt(robots / per_arena)`, so the density of robots
    /// per area stays that of `per_arena` robots in this arena. The scaled figures are written
    /// as overrides, so later [`Scenario::set`] calls keep them.
    pub fn scaled_for(&self, robots: usize, per_arena: usize) -> Scenario {
        let k = ((robots.max(1) as f64) / (per_arena.max(1) as f64))
            .sqrt()
            .max(1.0);
        let m = |v: f64| format!("\"{v}m\"");
        let pair = |p: (f64, f64)| format!("[{}, {}]", m(p.0 * k), m(p.1 * k));
        let obstacles: Vec<String> = self
            .arena
            .obstacles
            .iter()
            .map(|o| {
                let c = ((o.min.0 + o.max.0) / 2.0, (o.min.1 + o.max.1) / 2.0);
                let size = (o.max.0 - o.min.0, o.max.1 - o.min.1);
                format!(
                    "{{ center = {}, size = [{}, {}] }}",
                    pair(c),
                    m(size.0),
                    m(size.1)
                )
            })
            .collect();
        let mut s = self.clone();
        let sets: [(&str, String); 8] = [
            ("arena.origin", pair(self.arena.origin)),
            ("arena.width", m(self.arena.width * k)),
            ("arena.height", m(self.arena.height * k)),
            ("arena.obstacles", format!("[{}]", obstacles.join(", "))),
            ("landmarks.position", pair(self.landmarks.position)),
            ("home.position", pair(self.home.position)),
            ("robots.start_position", pair(self.robots.start_position)),
            ("robots.count", robots.max(1).to_string()),
        ];
        let pairs: Vec<(&str, &str)> = sets.iter().map(|(k, v)| (*k, v.as_str())).collect();
        // Scaling a valid scenario up keeps every rule; should it fail, the copy is unscaled.
        let _ = s.set_all(&pairs);
        s
    }

    /// An upper bound on how many targets `targets.separation` apart fit where the layout puts
    /// them (points at least `s` apart in a region are at most its area grown by `s/2`,
    /// divided by the area of a disc of radius `s/2`, times the hexagonal packing density).
    /// `None` when there is no separation rule.
    fn most_targets(&self) -> Option<usize> {
        let t = &self.targets;
        let s = t.separation;
        if s <= 0.0 {
            return None;
        }
        let grown = match t.layout {
            Layout::Uniform => {
                let w = (self.arena.width - 2.0 * t.wall_clearance).max(0.0) + s;
                let h = (self.arena.height - 2.0 * t.wall_clearance).max(0.0) + s;
                w * h
            }
            Layout::Clumped => std::f64::consts::PI * (t.cache_radius + s / 2.0).powi(2),
        };
        let disc = std::f64::consts::PI * (s / 2.0).powi(2);
        let density = std::f64::consts::PI / 12f64.sqrt();
        Some((grown * density / disc).floor().min(usize::MAX as f64) as usize)
    }

    /// A team of `robots` may run in this scenario: within [`MAX_ROBOTS`], and every death
    /// names one of its robots.
    pub fn check_team(&self, robots: usize) -> Result<(), ScenarioError> {
        if robots == 0 || robots > MAX_ROBOTS {
            return Err(ScenarioError {
                file: "--robots".into(),
                message: format!("a team has 1 to {MAX_ROBOTS} robots, got {robots}"),
                line: None,
                column: None,
                key: "robots.count".into(),
                hint: None,
            });
        }
        for (i, d) in self.faults.deaths.iter().enumerate() {
            if d.robot >= robots {
                let (file, line, column) = self
                    .death_locs
                    .get(i)
                    .map_or((self.name.clone(), None, None), |(f, l, c)| {
                        (f.clone(), Some(*l), Some(*c))
                    });
                return Err(ScenarioError {
                    file,
                    message: format!(
                        "robot {} dies, but the team has {robots} robot{} (0 to {})",
                        d.robot,
                        if robots == 1 { "" } else { "s" },
                        robots - 1
                    ),
                    line,
                    column,
                    key: format!("faults.deaths[{i}].robot"),
                    hint: Some("a death names a robot of the team by index".into()),
                });
            }
        }
        Ok(())
    }
}

/// Build and check a scenario: the user's keys over the default's, section by section, then the
/// rules across sections.
fn build(user: &Src, base: &Src, user_table: toml::Table) -> Result<Scenario, ScenarioError> {
    let l = Layered { user, base };
    let (arena, obstacle_spans) = arena::arena(&l)?;
    let home = sections::home(&l)?;
    let landmarks = sections::landmarks(&l)?;
    let targets = sections::targets(&l)?;
    let robots = sections::robots(&l)?;
    let ir = sections::ir(&l)?;
    let gripper = sections::gripper(&l)?;
    let beacon = sections::beacon(&l)?;
    let sonar = sections::sonar(&l)?;
    let camera = sections::camera(&l)?;
    let (faults, death_locs) = faults::faults(&l)?;
    let s = Scenario {
        name: user.name.to_string(),
        arena,
        home,
        landmarks,
        targets,
        robots,
        ir,
        gripper,
        beacon,
        sonar,
        camera,
        faults,
        user: user_table,
        death_locs,
    };
    arena::check_obstacles(&s, &obstacle_spans)?;
    s.check_consistency(user)?;
    Ok(s)
}
