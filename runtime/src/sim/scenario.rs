//! The scenario: every figure of the simulated world, read from TOML (the embedded
//! `scenarios/default.toml`, a user's file laid over it, and `key=value` overrides), checked,
//! and converted to SI `f64`s. A bad scenario gets a [`ScenarioError`] that points into the
//! TOML: line, column, key path and a hint.
//!
//! Owns the TOML shape and its validation; must not know the world's state, robots' programs
//! or the IR.

use super::units::{parse_quantity, Dim, UnitError};
use serde::Deserialize;
use std::fmt;
use toml::Spanned;

/// The embedded default scenario.
pub const DEFAULT_TOML: &str = include_str!("../../scenarios/default.toml");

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

// ---------------------------------------------------------------------------------------------
// The TOML shape. Every field is optional: a user's file gives only what it changes, the
// embedded default gives everything.

type Q = Spanned<String>;
type Pair = Spanned<Vec<Q>>;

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

macro_rules! section {
    ($name:ident { $($field:ident : $ty:ty),* $(,)? }) => {
        #[derive(Deserialize, Default, Debug)]
        #[serde(deny_unknown_fields)]
        struct $name { $($field: Option<$ty>,)* }
    };
}

section!(RawArena { origin: Pair, width: Q, height: Q, obstacles: Vec<Spanned<RawObstacle>> });
section!(RawHome {
    position: Pair,
    radius: Q
});
section!(RawLandmarks { position: Pair, facing: Q, l1: Q, l2: Q, colors: Spanned<Vec<Spanned<String>>>, height: Q });
section!(RawTargets { count: Spanned<i64>, layout: Spanned<String>, wall_clearance: Q, home_clearance: Q, separation: Q, cache_radius: Q });
section!(RawRobots { count: Spanned<i64>, radius: Q, speed: Q, turn_rate: Q, start: Spanned<String>, start_position: Pair, start_heading: Q, start_spacing: Q });
section!(RawIr {
    range: Q,
    front_half_angle: Q,
    side_min: Q,
    side_max: Q
});
section!(RawGripper {
    reach: Q,
    half_angle: Q
});
section!(RawBeacon { range: Q });
section!(RawCamera {
    fov: Q,
    vertical_fov: Q,
    servo_rate: Q,
    turret_limit: Q,
    max_oblique: Q,
    min_view_distance: Q,
    max_view_distance: Q,
    bearing_sigma: Q
});
section!(RawFaults { sensor_dropout: Spanned<f64>, deaths: Vec<Spanned<RawDeath>>, occluders: Vec<Spanned<RawOccluder>> });
section!(RawObstacle {
    center: Pair,
    size: Pair
});
section!(RawDeath { robot: Spanned<i64>, at: Q });
section!(RawOccluder {
    center: Pair,
    radius: Q,
    a: Pair,
    b: Pair,
    from: Q,
    until: Q
});

#[derive(Deserialize, Default, Debug)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    #[serde(default)]
    arena: RawArena,
    #[serde(default)]
    home: RawHome,
    #[serde(default)]
    landmarks: RawLandmarks,
    #[serde(default)]
    targets: RawTargets,
    #[serde(default)]
    robots: RawRobots,
    #[serde(default)]
    ir: RawIr,
    #[serde(default)]
    gripper: RawGripper,
    #[serde(default)]
    beacon: RawBeacon,
    #[serde(default)]
    camera: RawCamera,
    #[serde(default)]
    faults: RawFaults,
}

/// A parsed TOML text with its name, for locating errors.
struct Src<'a> {
    name: &'a str,
    text: &'a str,
    raw: RawScenario,
}

fn line_col(text: &str, offset: usize) -> (u32, u32) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let col = before
        .rfind('\n')
        .map_or(before, |i| &before[i + 1..])
        .chars()
        .count()
        + 1;
    (
        u32::try_from(line).unwrap_or(u32::MAX),
        u32::try_from(col).unwrap_or(u32::MAX),
    )
}

/// The dotted key path at a byte offset: the enclosing `[table]` header, the first key of the
/// offset's line and, inside an inline table, the nearest key before the offset. Best effort
/// (used for errors the TOML crate reports by span only).
fn key_path_at(text: &str, offset: usize) -> String {
    let offset = offset.min(text.len());
    let mut header = String::new();
    let mut line_start = 0;
    for (i, line) in text.split_inclusive('\n').scan(0usize, |pos, l| {
        let start = *pos;
        *pos += l.len();
        Some((start, l))
    }) {
        if i > offset {
            break;
        }
        line_start = i;
        let t = line.trim();
        if t.starts_with('[') {
            header = t
                .trim_start_matches('[')
                .split(']')
                .next()
                .unwrap_or("")
                .trim()
                .to_string();
        }
    }
    let line_end = text[line_start..]
        .find('\n')
        .map_or(text.len(), |e| line_start + e);
    let line = &text[line_start..line_end];
    if line.trim_start().starts_with('[') {
        return header;
    }
    let upto = &line[..(offset - line_start).min(line.len())];
    let is_key = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
    let word_at_offset: String = line[upto.len()..]
        .chars()
        .take_while(|&c| is_key(c))
        .collect();
    let mut keys: Vec<String> = Vec::new();
    // Keys are the words directly followed by '='.
    let mut rest = upto;
    while let Some(eq) = rest.find('=') {
        let k: String = rest[..eq]
            .trim_end()
            .chars()
            .rev()
            .take_while(|&c| is_key(c))
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect();
        if !k.is_empty() {
            keys.push(k);
        }
        rest = &rest[eq + 1..];
    }
    let mut path: Vec<String> = Vec::new();
    if !header.is_empty() {
        path.push(header);
    }
    match keys.len() {
        0 => {
            if !word_at_offset.is_empty() {
                path.push(word_at_offset);
            }
        }
        1 => {
            path.push(keys[0].clone());
            // The offset sits on a nested key not yet followed by '=' in `upto`.
            if line[upto.len()..]
                .trim_start_matches(is_key)
                .trim_start()
                .starts_with('=')
                && !word_at_offset.is_empty()
                && word_at_offset != keys[0]
            {
                path.push(word_at_offset);
            }
        }
        _ => {
            path.push(keys[0].clone());
            let inner = if line[upto.len()..]
                .trim_start_matches(is_key)
                .trim_start()
                .starts_with('=')
                && !word_at_offset.is_empty()
            {
                word_at_offset
            } else {
                keys[keys.len() - 1].clone()
            };
            path.push(inner);
        }
    }
    path.join(".")
}

fn hint_for_serde(message: &str) -> Option<String> {
    if message.contains("unknown field") {
        if let Some(i) = message.find("expected one of") {
            return Some(message[i..].to_string());
        }
        if let Some(i) = message.find("expected") {
            return Some(message[i..].to_string());
        }
        Some("remove the key; docs/spec.md lists every key".into())
    } else if message.contains("expected a string") {
        Some("write quantities as strings with a unit, e.g. \"0.7m\", \"5s\", \"90deg\"".into())
    } else if message.contains("invalid length") || message.contains("expected an array") {
        Some("write a position as [\"x\", \"y\"] with units, e.g. [\"1.5m\", \"0m\"]".into())
    } else if message.contains("invalid type") {
        Some("see docs/spec.md for the key's type".into())
    } else {
        None
    }
}

fn parse_raw<'a>(name: &'a str, text: &'a str) -> Result<Src<'a>, ScenarioError> {
    match toml::from_str::<RawScenario>(text) {
        Ok(raw) => Ok(Src { name, text, raw }),
        Err(e) => {
            let message = e.message().trim().to_string();
            let (line, column, key) = match e.span() {
                Some(span) => {
                    let (l, c) = line_col(text, span.start);
                    (Some(l), Some(c), key_path_at(text, span.start))
                }
                None => (None, None, String::new()),
            };
            let hint = hint_for_serde(&message);
            let message = match message.find(", expected") {
                Some(i) if message.contains("unknown field") => message[..i].to_string(),
                _ => message,
            };
            Err(ScenarioError {
                file: name.to_string(),
                message,
                line,
                column,
                key,
                hint,
            })
        }
    }
}

impl Src<'_> {
    fn error(
        &self,
        span: std::ops::Range<usize>,
        key: &str,
        message: String,
        hint: Option<String>,
    ) -> ScenarioError {
        let (l, c) = line_col(self.text, span.start);
        ScenarioError {
            file: self.name.to_string(),
            message,
            line: Some(l),
            column: Some(c),
            key: key.to_string(),
            hint,
        }
    }

    fn quantity(&self, q: &Q, key: &str, dim: Dim) -> Result<f64, ScenarioError> {
        parse_quantity(q.get_ref(), dim).map_err(|e| {
            let hint = match &e {
                UnitError::UnknownUnit(_) | UnitError::MissingUnit => Some(dim.hint()),
                _ => Some(format!("write a {} like {}", dim.name(), dim.example())),
            };
            self.error(q.span(), key, e.to_string(), hint)
        })
    }

    fn pair(&self, p: &Pair, key: &str) -> Result<(f64, f64), ScenarioError> {
        let [x, y] = p.get_ref().as_slice() else {
            return Err(self.error(
                p.span(),
                key,
                format!("a position has 2 coordinates, got {}", p.get_ref().len()),
                Some("write [\"x\", \"y\"] with units, e.g. [\"1.5m\", \"0m\"]".into()),
            ));
        };
        Ok((
            self.quantity(x, key, Dim::Length)?,
            self.quantity(y, key, Dim::Length)?,
        ))
    }
}

/// The user's source and the default's, read field by field: the user's value if given.
struct Layered<'a> {
    user: &'a Src<'a>,
    base: &'a Src<'a>,
}

fn missing(key: &str) -> ScenarioError {
    ScenarioError {
        file: "default.toml".into(),
        message: "the default scenario has no value for this key".into(),
        line: None,
        column: None,
        key: key.into(),
        hint: Some("this is a bug in the embedded default scenario".into()),
    }
}

macro_rules! pick {
    ($l:expr, $sec:ident . $f:ident) => {{
        let key = concat!(stringify!($sec), ".", stringify!($f));
        match (&$l.user.raw.$sec.$f, &$l.base.raw.$sec.$f) {
            (Some(v), _) => Ok((v, $l.user, key)),
            (None, Some(v)) => Ok((v, $l.base, key)),
            (None, None) => Err(missing(key)),
        }
    }};
}

impl Layered<'_> {
    /// A positive quantity no larger than `max` (a resource limit or a physical bound).
    fn at_most(
        &self,
        got: Result<(&Q, &Src, &'static str), ScenarioError>,
        dim: Dim,
        max: f64,
        unit: &str,
    ) -> Result<f64, ScenarioError> {
        let (q, src, key) = got?;
        let v = self.quantity_of(Ok((q, src, key)), dim, 0.0, true)?;
        if v > max {
            return Err(src.error(
                q.span(),
                key,
                format!(
                    "\"{}\" is above the limit of {} {unit}",
                    q.get_ref(),
                    (max * 1e6).round() / 1e6
                ),
                Some("docs/spec.md lists the limits of a scenario".into()),
            ));
        }
        Ok(v)
    }

    fn quantity_of(
        &self,
        got: Result<(&Q, &Src, &'static str), ScenarioError>,
        dim: Dim,
        min: f64,
        positive: bool,
    ) -> Result<f64, ScenarioError> {
        let (q, src, key) = got?;
        let v = src.quantity(q, key, dim)?;
        if v < min || (positive && v <= 0.0) {
            let what = if positive {
                "positive"
            } else {
                "at least the minimum"
            };
            return Err(src.error(
                q.span(),
                key,
                format!("must be {what}, got \"{}\"", q.get_ref()),
                Some(format!("use a {} like {}", dim.name(), dim.example())),
            ));
        }
        Ok(v)
    }
}

fn build(user: &Src, base: &Src, user_table: toml::Table) -> Result<Scenario, ScenarioError> {
    let l = Layered { user, base };
    let pos = |got: Result<(&Pair, &Src, &'static str), ScenarioError>| -> Result<(f64, f64), ScenarioError> {
        let (p, src, key) = got?;
        src.pair(p, key)
    };
    let len = |got, positive| {
        l.quantity_of(
            got,
            Dim::Length,
            if positive { 0.0 } else { f64::NEG_INFINITY },
            positive,
        )
    };
    let nonneg_len = |got| l.quantity_of(got, Dim::Length, 0.0, false);
    let ang = |got| l.quantity_of(got, Dim::Angle, f64::NEG_INFINITY, false);
    let pos_ang = |got| l.quantity_of(got, Dim::Angle, 0.0, true);

    // arena
    let origin = pos(pick!(l, arena.origin))?;
    let width = l.at_most(pick!(l, arena.width), Dim::Length, MAX_ARENA_SIDE_M, "m")?;
    let height = l.at_most(pick!(l, arena.height), Dim::Length, MAX_ARENA_SIDE_M, "m")?;
    let (obstacles_raw, osrc) = match (&user.raw.arena.obstacles, &base.raw.arena.obstacles) {
        (Some(v), _) => (v.as_slice(), user),
        (None, Some(v)) => (v.as_slice(), base),
        (None, None) => (&[][..], base),
    };
    let mut obstacles = Vec::with_capacity(obstacles_raw.len());
    let mut obstacle_spans = Vec::with_capacity(obstacles_raw.len());
    for (i, so) in obstacles_raw.iter().enumerate() {
        let o = so.get_ref();
        let k = |f: &str| format!("arena.obstacles[{i}].{f}");
        let c = match &o.center {
            Some(p) => osrc.pair(p, &k("center"))?,
            None => return Err(missing_in(osrc, "arena.obstacles", i, "center", so.span())),
        };
        let s = match &o.size {
            Some(p) => osrc.pair(p, &k("size"))?,
            None => return Err(missing_in(osrc, "arena.obstacles", i, "size", so.span())),
        };
        if !(s.0 > 0.0 && s.1 > 0.0) {
            return Err(osrc.error(
                o.size.as_ref().map_or(so.span(), |p| p.span()),
                &k("size"),
                format!(
                    "an obstacle's size must be positive, got ({}, {}) m",
                    s.0, s.1
                ),
                Some("e.g. size = [\"0.5m\", \"0.5m\"]".into()),
            ));
        }
        obstacles.push(Rect {
            min: (c.0 - s.0 / 2.0, c.1 - s.1 / 2.0),
            max: (c.0 + s.0 / 2.0, c.1 + s.1 / 2.0),
        });
        obstacle_spans.push((osrc, so.span()));
    }
    let arena = Arena {
        origin,
        width,
        height,
        obstacles,
    };

    let home = Home {
        position: pos(pick!(l, home.position))?,
        radius: len(pick!(l, home.radius), true)?,
    };

    let (colors_v, csrc, ckey) = pick!(l, landmarks.colors)?;
    if colors_v.get_ref().len() != 3 {
        return Err(csrc.error(
            colors_v.span(),
            ckey,
            format!("expected 3 colors, got {}", colors_v.get_ref().len()),
            Some("give landmarks 1, 2, 3, e.g. [\"red\", \"green\", \"blue\"]".into()),
        ));
    }
    let mut colors = [0u8; 3];
    for (i, c) in colors_v.get_ref().iter().enumerate() {
        colors[i] = mindart_lang::types::color_index(c.get_ref()).ok_or_else(|| {
            csrc.error(
                c.span(),
                ckey,
                format!("unknown color \"{}\"", c.get_ref()),
                Some(format!(
                    "use one of {}",
                    mindart_lang::types::COLORS.join(", ")
                )),
            )
        })?;
    }
    if colors[0] == colors[1] || colors[1] == colors[2] || colors[0] == colors[2] {
        return Err(csrc.error(
            colors_v.span(),
            ckey,
            "the three landmarks must have distinct colors".into(),
            Some("localization tells the landmarks apart by color".into()),
        ));
    }
    let landmarks = Landmarks {
        position: pos(pick!(l, landmarks.position))?,
        facing: ang(pick!(l, landmarks.facing))?,
        l1: len(pick!(l, landmarks.l1), true)?,
        l2: len(pick!(l, landmarks.l2), true)?,
        colors,
        height: len(pick!(l, landmarks.height), true)?,
    };

    let count = |got: Result<(&Spanned<i64>, &Src, &'static str), ScenarioError>,
                 min: i64,
                 max: i64|
     -> Result<usize, ScenarioError> {
        let (v, src, key) = got?;
        let n = *v.get_ref();
        if n < min || n > max {
            return Err(src.error(
                v.span(),
                key,
                format!("must be between {min} and {max}, got {n}"),
                None,
            ));
        }
        Ok(n as usize)
    };
    let (layout_v, lsrc, lkey) = pick!(l, targets.layout)?;
    let layout = Layout::parse(layout_v.get_ref()).ok_or_else(|| {
        lsrc.error(
            layout_v.span(),
            lkey,
            format!("unknown layout \"{}\"", layout_v.get_ref()),
            Some("use \"uniform\" or \"clumped\"".into()),
        )
    })?;
    let targets = Targets {
        count: count(pick!(l, targets.count), 0, MAX_TARGETS as i64)?,
        layout,
        wall_clearance: nonneg_len(pick!(l, targets.wall_clearance))?,
        home_clearance: nonneg_len(pick!(l, targets.home_clearance))?,
        separation: nonneg_len(pick!(l, targets.separation))?,
        cache_radius: len(pick!(l, targets.cache_radius), true)?,
    };

    let (start_v, ssrc, skey) = pick!(l, robots.start)?;
    let start = match start_v.get_ref().as_str() {
        "home" => StartPlacement::Home,
        "scattered" => StartPlacement::Scattered,
        other => {
            return Err(ssrc.error(
                start_v.span(),
                skey,
                format!("unknown start placement \"{other}\""),
                Some("use \"home\" or \"scattered\"".into()),
            ))
        }
    };
    let robots = Robots {
        count: count(pick!(l, robots.count), 1, MAX_ROBOTS as i64)?,
        radius: len(pick!(l, robots.radius), true)?,
        speed: l.at_most(pick!(l, robots.speed), Dim::Speed, MAX_SPEED_M_S, "m/s")?,
        turn_rate: l.at_most(
            pick!(l, robots.turn_rate),
            Dim::AngularSpeed,
            MAX_TURN_RATE_RAD_S,
            "rad/s",
        )?,
        start,
        start_position: pos(pick!(l, robots.start_position))?,
        start_heading: ang(pick!(l, robots.start_heading))?,
        start_spacing: len(pick!(l, robots.start_spacing), true)?,
    };

    let ir = Ir {
        range: len(pick!(l, ir.range), true)?,
        front_half_angle: pos_ang(pick!(l, ir.front_half_angle))?,
        side_min: ang(pick!(l, ir.side_min))?,
        side_max: ang(pick!(l, ir.side_max))?,
    };
    let gripper = Gripper {
        reach: len(pick!(l, gripper.reach), true)?,
        half_angle: pos_ang(pick!(l, gripper.half_angle))?,
    };
    let beacon = Beacon {
        range: len(pick!(l, beacon.range), true)?,
    };
    let camera = Camera {
        fov: l.at_most(
            pick!(l, camera.fov),
            Dim::Angle,
            std::f64::consts::TAU + 1e-9,
            "rad (360deg)",
        )?,
        vertical_fov: l.at_most(
            pick!(l, camera.vertical_fov),
            Dim::Angle,
            std::f64::consts::PI + 1e-9,
            "rad (180deg)",
        )?,
        servo_rate: l.quantity_of(pick!(l, camera.servo_rate), Dim::AngularSpeed, 0.0, true)?,
        turret_limit: pos_ang(pick!(l, camera.turret_limit))?,
        max_oblique: pos_ang(pick!(l, camera.max_oblique))?,
        min_view_distance: nonneg_len(pick!(l, camera.min_view_distance))?,
        max_view_distance: len(pick!(l, camera.max_view_distance), true)?,
        bearing_sigma: l.quantity_of(pick!(l, camera.bearing_sigma), Dim::Angle, 0.0, false)?,
    };

    let (p, psrc, pkey) = pick!(l, faults.sensor_dropout)?;
    let dropout = *p.get_ref();
    if !(0.0..=1.0).contains(&dropout) {
        return Err(psrc.error(
            p.span(),
            pkey,
            format!("a probability must be in [0, 1], got {dropout}"),
            Some("e.g. 0.05 for a 5% dropout".into()),
        ));
    }
    let (deaths_raw, dsrc) = match (&user.raw.faults.deaths, &base.raw.faults.deaths) {
        (Some(v), _) => (v.as_slice(), user),
        (None, Some(v)) => (v.as_slice(), base),
        (None, None) => (&[][..], base),
    };
    let mut deaths = Vec::new();
    let mut death_locs = Vec::new();
    for (i, sd) in deaths_raw.iter().enumerate() {
        let d = sd.get_ref();
        let k = |f: &str| format!("faults.deaths[{i}].{f}");
        let robot = match &d.robot {
            Some(r) if *r.get_ref() >= 0 => *r.get_ref() as usize,
            Some(r) => {
                return Err(dsrc.error(
                    r.span(),
                    &k("robot"),
                    "a robot index is at least 0".into(),
                    None,
                ))
            }
            None => return Err(missing_in(dsrc, "faults.deaths", i, "robot", sd.span())),
        };
        let at = match &d.at {
            Some(q) => time(dsrc, q, &k("at"))?,
            None => return Err(missing_in(dsrc, "faults.deaths", i, "at", sd.span())),
        };
        deaths.push(Death {
            robot,
            at_ms: secs_to_ms(at),
        });
        let (dl, dc) = line_col(
            dsrc.text,
            d.robot.as_ref().map_or(sd.span(), |r| r.span()).start,
        );
        death_locs.push((dsrc.name.to_string(), dl, dc));
    }
    let (occ_raw, osrc) = match (&user.raw.faults.occluders, &base.raw.faults.occluders) {
        (Some(v), _) => (v.as_slice(), user),
        (None, Some(v)) => (v.as_slice(), base),
        (None, None) => (&[][..], base),
    };
    let mut occluders = Vec::new();
    for (i, so) in occ_raw.iter().enumerate() {
        let o = so.get_ref();
        let k = |f: &str| format!("faults.occluders[{i}].{f}");
        let shape = match (&o.center, &o.radius, &o.a, &o.b) {
            (Some(c), Some(r), None, None) => {
                let radius = osrc.quantity(r, &k("radius"), Dim::Length)?;
                if radius <= 0.0 {
                    return Err(osrc.error(
                        r.span(),
                        &k("radius"),
                        format!("must be positive, got \"{}\"", r.get_ref()),
                        Some("e.g. radius = \"0.3m\"".into()),
                    ));
                }
                OccluderShape::Disc {
                    center: osrc.pair(c, &k("center"))?,
                    radius,
                }
            }
            (None, None, Some(a), Some(b)) => OccluderShape::Segment {
                a: osrc.pair(a, &k("a"))?,
                b: osrc.pair(b, &k("b"))?,
            },
            _ => {
                return Err(osrc.error(
                    so.span(),
                    &format!("faults.occluders[{i}]"),
                    "an occluder is a disc (center, radius) or a segment (a, b)".into(),
                    Some("e.g. { center = [\"1m\", \"0m\"], radius = \"0.3m\" }".into()),
                ))
            }
        };
        let from = match &o.from {
            Some(q) => secs_to_ms(time(osrc, q, &k("from"))?),
            None => 0,
        };
        let until = match &o.until {
            Some(q) => secs_to_ms(time(osrc, q, &k("until"))?),
            None => u32::MAX,
        };
        if from > until {
            return Err(osrc.error(
                o.from.as_ref().map_or(so.span(), |q| q.span()),
                &k("from"),
                format!("`from` ({} ms) is after `until` ({until} ms)", from),
                Some("an occluder is active from `from` until `until`".into()),
            ));
        }
        occluders.push(Occluder {
            shape,
            from_ms: from,
            until_ms: until,
        });
    }
    let faults = Faults {
        sensor_dropout: dropout,
        deaths,
        occluders,
    };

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
        camera,
        faults,
        user: user_table,
        death_locs,
    };
    for (i, (o, (src, span))) in s.arena.obstacles.iter().zip(&obstacle_spans).enumerate() {
        let b = s.arena.bounds();
        let what = if o.contains(s.home.position) {
            Some("covers home")
        } else if o.contains(s.robots.start_position) {
            Some("covers the robots' start")
        } else if o.min.0 <= b.min.0
            && o.min.1 <= b.min.1
            && o.max.0 >= b.max.0
            && o.max.1 >= b.max.1
        {
            Some("covers the whole arena")
        } else {
            None
        };
        if let Some(what) = what {
            return Err(src.error(
                span.clone(),
                &format!("arena.obstacles[{i}]"),
                format!("obstacle {i} {what}"),
                Some("move or shrink the obstacle".into()),
            ));
        }
    }
    s.check_consistency(user)?;
    Ok(s)
}

/// A key missing from the `index`-th entry (at `span`) of an array of tables.
fn missing_in(
    src: &Src,
    array: &str,
    index: usize,
    key: &str,
    span: std::ops::Range<usize>,
) -> ScenarioError {
    src.error(
        span,
        &format!("{array}[{index}].{key}"),
        "missing key".into(),
        Some("docs/spec.md lists every key".into()),
    )
}

/// A time of the run: a duration that is not negative.
fn time(src: &Src, q: &Q, key: &str) -> Result<f64, ScenarioError> {
    let v = src.quantity(q, key, Dim::Duration)?;
    if v < 0.0 {
        return Err(src.error(
            q.span(),
            key,
            format!("a time of the run is at least 0, got \"{}\"", q.get_ref()),
            Some("times count from the start of the run, e.g. \"120s\"".into()),
        ));
    }
    Ok(v)
}

fn secs_to_ms(s: f64) -> u32 {
    mindart_lang::ir::secs_to_ms(s as f32)
}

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

    /// Cross-key rules: home, start and landmarks inside the arena.
    fn check_consistency(&self, user: &Src) -> Result<(), ScenarioError> {
        let b = self.arena.bounds();
        let eps = 1e-9;
        let inside = |p: (f64, f64)| {
            p.0 >= b.min.0 - eps
                && p.0 <= b.max.0 + eps
                && p.1 >= b.min.1 - eps
                && p.1 <= b.max.1 + eps
        };
        let err = |key: &str, message: String, hint: &str| {
            let (line, column) =
                find_key_line(user.text, key).map_or((None, None), |(l, c)| (Some(l), Some(c)));
            ScenarioError {
                file: user.name.to_string(),
                message,
                line,
                column,
                key: key.into(),
                hint: Some(hint.into()),
            }
        };
        // A point outside the arena: blame the key the user wrote. When they moved or resized
        // the arena but left the point at the default's value, it is the arena that is wrong.
        let outside = |key: &str, what: String, hint: &str| {
            let arena_keys = ["arena.origin", "arena.width", "arena.height"];
            let blame = if find_key_line(user.text, key).is_none() {
                arena_keys
                    .iter()
                    .find(|k| find_key_line(user.text, k).is_some())
                    .copied()
            } else {
                None
            };
            let spans = format!(
                "the arena spans x {} to {} m, y {} to {} m",
                b.min.0, b.max.0, b.min.1, b.max.1
            );
            match blame {
                Some(k) => err(
                    k,
                    format!("{what} (`{key}`, not set here) is outside the arena: {spans}"),
                    "an arena's origin is its lower-left corner; check arena.origin, width and height",
                ),
                None => err(key, format!("{what} is outside the arena: {spans}"), hint),
            }
        };
        if !inside(self.home.position) {
            return Err(outside(
                "home.position",
                "home".into(),
                "move home or enlarge the arena",
            ));
        }
        if !inside(self.robots.start_position) {
            return Err(outside(
                "robots.start_position",
                "the start".into(),
                "move the start or enlarge the arena",
            ));
        }
        for p in super::localize::landmark_positions(&self.landmarks) {
            if !inside(p) {
                return Err(outside(
                    "landmarks.position",
                    format!("a landmark at ({:.2}, {:.2})", p.0, p.1),
                    "put the landmarks on a wall, facing into the arena",
                ));
            }
        }
        if self.ir.side_min > self.ir.side_max {
            return Err(err(
                "ir.side_min",
                "side_min is above side_max".into(),
                "a side sensor's cone runs from side_min to side_max, e.g. 30deg and 150deg",
            ));
        }
        let short = self.arena.width.min(self.arena.height);
        if 2.0 * self.robots.radius >= short {
            return Err(err(
                "robots.radius",
                format!(
                    "a robot {} m across does not fit in an arena {short} m wide",
                    2.0 * self.robots.radius
                ),
                "a MinDART robot has a radius of about 0.15m",
            ));
        }
        if let Some(most) = self.most_targets() {
            if self.targets.count > most {
                return Err(err(
                    "targets.count",
                    format!(
                        "{} targets {} m apart do not fit: at most {most} do",
                        self.targets.count, self.targets.separation
                    ),
                    "lower targets.count or targets.separation, or enlarge the arena",
                ));
            }
        }
        if self.camera.min_view_distance >= self.camera.max_view_distance {
            return Err(err(
                "camera.min_view_distance",
                "min_view_distance must be below max_view_distance".into(),
                "e.g. 0.5m and 12m",
            ));
        }
        Ok(())
    }
}

/// Where `section.key` is written in a text (for cross-key errors), if it is.
fn find_key_line(text: &str, key: &str) -> Option<(u32, u32)> {
    let (sec, k) = key.split_once('.')?;
    let mut in_sec = false;
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let t = line.trim();
        if t.starts_with('[') {
            in_sec = t.trim_matches(|c| c == '[' || c == ']').trim() == sec;
        } else if in_sec {
            if let Some(rest) = t.strip_prefix(k) {
                if rest.trim_start().starts_with('=') {
                    let col = line.len() - line.trim_start().len();
                    return Some(line_col(text, offset + col));
                }
            }
        }
        offset += line.len();
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_path_of_inline_and_plain_keys() {
        let text = "[arena]\nwidth = 8\nobstacles = [ { center = [\"1m\", \"1m\"], sise = 1 } ]\n";
        let w = text.find("8").unwrap_or(0);
        assert_eq!(key_path_at(text, w), "arena.width");
        let s = text.find("sise").unwrap_or(0);
        assert_eq!(key_path_at(text, s), "arena.obstacles.sise");
        let h = text.find("arena").unwrap_or(0);
        assert_eq!(key_path_at(text, h), "arena");
    }

    #[test]
    fn line_col_is_one_based() {
        assert_eq!(line_col("ab\ncd", 0), (1, 1));
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
    }
}
