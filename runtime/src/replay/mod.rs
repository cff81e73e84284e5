//! `mindartc replay`: a trace file (TEAM-5a/5b of `docs/spec.md`) turned into one
//! self-contained HTML page that animates the run — arena, robots, targets, and per robot a
//! timeline of its state, running behavior, locks and misses (rule REPLAY-1..3).
//!
//! Owns the compact form the page embeds (poses quantized to mm and mrad, delta coded as
//! zigzag varints in base64, decimated to a sample budget; program points, events and var
//! changes per robot) and the page itself: the assets under `assets/`, concatenated here at
//! build time with `include_str!`. Must not know how a run is produced: it reads only the
//! trace's records, so a team run and a scripted replay (`run --script`) open alike.

mod encode;

pub use encode::{decode_varints, encode_varints, from_base64, to_base64, unzigzag, zigzag};

use serde_json::{json, Value as Json};
use std::fmt;

/// By default at most this many robot poses (robots × frames) are embedded: about 8 MB of
/// page at typical speeds, which a browser decodes in well under a second. Longer or larger
/// runs keep every k-th pose record (REPLAY-1).
pub const DEFAULT_MAX_POSES: usize = 2_000_000;

/// The page's parts, in the order they are concatenated.
const PAGE: &str = include_str!("assets/page.html");
const CSS: &str = include_str!("assets/style.css");
const JS: [&str; 5] = [
    include_str!("assets/decode.js"),
    include_str!("assets/model.js"),
    include_str!("assets/arena.js"),
    include_str!("assets/lanes.js"),
    include_str!("assets/app.js"),
];

/// A trace the page cannot be built from, with the line it was met on.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ReplayError {
    /// 1-based line of the trace file (0: the file as a whole).
    pub line: usize,
    pub message: String,
    pub hint: &'static str,
}

impl fmt::Display for ReplayError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(f, "line {}: ", self.line)?;
        }
        write!(f, "{}\n  help: {}", self.message, self.hint)
    }
}

const HINT_FORMAT: &str =
    "write the trace with `mindartc run PROGRAM --trace FILE.jsonl` (or `run --script`)";

/// The event kinds the page shows, in the order of their codes in the embedded streams.
/// Commands, ready/unready and device save/restore are left out: the page draws their effect
/// (poses, program points), not the events.
pub const EVENT_KINDS: [&str; 24] = [
    "Start",
    "Preempt",
    "Resume",
    "Finish",
    "Stop",
    "Block",
    "Unblock",
    "Deadlock",
    "LockTake",
    "LockRelease",
    "OpStart",
    "OpEnd",
    "OpAbort",
    "OpFault",
    "StateChange",
    "Grab",
    "Drop",
    "Returned",
    "Collision",
    "Localized",
    "Death",
    "DeadlineMiss",
    "Inversion",
    "Dropout",
];

/// The kinds also listed for the whole team in time order (`marks`), which the page reads at
/// once: what one can jump to, and what moves targets or ends a robot. A robot's full event
/// list is decoded only when its lane or panel is shown.
pub const MARK_KINDS: [&str; 7] = [
    "DeadlineMiss",
    "Collision",
    "Grab",
    "Drop",
    "Returned",
    "Death",
    "Deadlock",
];

/// A crowded team collides all the time (1,000 robots in the forager's arena: millions of
/// contact episodes an hour); above this many, collisions stay in the robots' own event lists
/// only, and the page's *next collision* looks there (REPLAY-1).
pub const MAX_COLLISION_MARKS: usize = 100_000;

/// Options of one replay.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReplayOptions {
    /// Most robot poses embedded (robots × frames); see [`DEFAULT_MAX_POSES`].
    pub max_poses: usize,
}

impl Default for ReplayOptions {
    fn default() -> Self {
        ReplayOptions {
            max_poses: DEFAULT_MAX_POSES,
        }
    }
}

/// One robot's streams while reading the trace.
#[derive(Default)]
struct RobotData {
    /// Program points at their changes: `(t, state, behavior + 1, pc + 1)`.
    points: Vec<[u64; 4]>,
    /// `(t, kind, args)`.
    events: Vec<(u64, usize, Vec<u64>)>,
    /// `[t, var, value as text]`.
    vars: Vec<Json>,
}

/// Every `k`-th pose record (and the last) keeps at most `max` robot poses: the decimation
/// factor for `records` pose records of `robots` robots (REPLAY-1).
pub fn decimation(records: usize, robots: usize, max: usize) -> usize {
    let per_record = robots.max(1);
    let budget = (max / per_record).max(2);
    if records <= budget {
        1
    } else {
        // Keeping records 0, k, 2k, ... and the last must fit in the budget.
        (records - 1).div_ceil(budget - 1).max(1)
    }
}

/// The indices of the pose records kept at decimation `k`: 0, k, 2k, ... and the last.
pub fn kept_records(records: usize, k: usize) -> Vec<usize> {
    let mut v: Vec<usize> = (0..records).step_by(k.max(1)).collect();
    if records > 0 && v.last() != Some(&(records - 1)) {
        v.push(records - 1);
    }
    v
}

fn quantize(v: f64) -> i64 {
    (v * 1000.0).round() as i64
}

fn err(line: usize, message: impl Into<String>) -> ReplayError {
    ReplayError {
        line,
        message: message.into(),
        hint: HINT_FORMAT,
    }
}

/// A value of a `Vars` record as the page shows it (`{"Num": 1.5}` → `1.5`).
fn value_text(v: &Json) -> String {
    match v {
        Json::String(s) => match s.as_str() {
            "Unit" => "()".into(),
            "None" => "none".into(),
            _ => s.clone(),
        },
        Json::Object(o) => match o.iter().next() {
            Some((k, x)) => match (k.as_str(), x) {
                ("Color", Json::Number(n)) => {
                    let i = n.as_u64().unwrap_or(u64::MAX) as usize;
                    mindart_lang::types::COLORS
                        .get(i)
                        .map_or_else(|| n.to_string(), |c| (*c).to_string())
                }
                ("Pos" | "Pose", Json::Array(a)) => {
                    let parts: Vec<String> = a.iter().map(|x| x.to_string()).collect();
                    format!("({})", parts.join(", "))
                }
                (_, x) => x.to_string(),
            },
            None => "?".into(),
        },
        x => x.to_string(),
    }
}

/// The embedded data of a trace: the header's tables and the run in compact streams.
pub fn encode_trace(text: &str, opts: ReplayOptions) -> Result<Json, ReplayError> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let header: Json = match lines.next() {
        None => return Err(err(0, "the trace is empty")),
        Some((i, l)) => serde_json::from_str(l)
            .map_err(|e| err(i + 1, format!("the header is not JSON: {e}")))?,
    };
    if header["record"] != "header" || header["format"] != "mindartc-trace" {
        return Err(err(
            1,
            "the first line is not a mindartc trace header (a trace of format version 1 starts with one)",
        ));
    }
    if header["version"] != 1 {
        return Err(ReplayError {
            line: 1,
            message: format!(
                "trace format version {} is not one this viewer knows (it reads version 1)",
                header["version"]
            ),
            hint: "replay it with the mindartc that wrote it",
        });
    }
    let robots = header["robots"].as_u64().unwrap_or(1).max(1) as usize;
    if robots > crate::sim::scenario::MAX_ROBOTS {
        return Err(err(
            1,
            format!("the header's team of {robots} robots is above the limit"),
        ));
    }
    let flat_base: Vec<u64> = header["behaviors"]
        .as_array()
        .map(|states| {
            let mut acc = 0u64;
            states
                .iter()
                .map(|s| {
                    let b = acc;
                    acc += s.as_array().map_or(0, Vec::len) as u64;
                    b
                })
                .collect()
        })
        .unwrap_or_default();
    let flat = |b: &Json| -> Option<u64> {
        let s = b.get(0)?.as_u64()?;
        let i = b.get(1)?.as_u64()?;
        Some(flat_base.get(s as usize)? + i)
    };

    let mut per: Vec<RobotData> = (0..robots).map(|_| RobotData::default()).collect();
    let mut pose_times: Vec<u64> = Vec::new();
    let mut pose_lines: Vec<(usize, &str)> = Vec::new();
    let mut targets: Vec<Json> = Vec::new();
    let mut end_ms = 0u64;
    for (i, line) in lines {
        let no = i + 1;
        // Pose records are most of a trace: keep their text and parse only the kept ones.
        if line.contains("\"event\":\"Poses\"") {
            let t = serde_json::from_str::<Json>(line)
                .map_err(|e| err(no, format!("not JSON: {e}")))?["t_ms"]
                .as_u64()
                .ok_or_else(|| err(no, "a Poses record without `t_ms`"))?;
            end_ms = end_ms.max(t);
            pose_times.push(t);
            pose_lines.push((no, line));
            continue;
        }
        let r: Json = serde_json::from_str(line).map_err(|e| err(no, format!("not JSON: {e}")))?;
        let t = r["t_ms"]
            .as_u64()
            .ok_or_else(|| err(no, "a record without `t_ms`"))?;
        end_ms = end_ms.max(t);
        let ev = r["event"].as_str().unwrap_or("");
        let robot = r["robot"].as_u64().unwrap_or(0) as usize;
        if ev == "Programs" {
            let Some(ps) = r["programs"].as_array() else {
                return Err(err(no, "a Programs record without `programs`"));
            };
            for (ri, p) in ps.iter().enumerate().take(robots) {
                let v = |k: usize| p.get(k).and_then(Json::as_u64);
                let pt = [
                    t,
                    v(0).unwrap_or(0),
                    v(1).map_or(0, |b| b + 1),
                    v(2).map_or(0, |pc| pc + 1),
                ];
                let d = &mut per[ri];
                if !matches!(d.points.last(), Some(l) if l[1..] == pt[1..]) {
                    d.points.push(pt);
                }
            }
            continue;
        }
        if ev == "TargetAppear" {
            targets.push(json!([r["x"], r["y"]]));
            continue;
        }
        let Some(d) = per.get_mut(robot) else {
            return Err(err(
                no,
                format!("robot {robot} is not in the header's team of {robots}"),
            ));
        };
        if ev == "Vars" {
            for pair in r["vars"].as_array().into_iter().flatten() {
                d.vars.push(json!([t, pair[0], value_text(&pair[1])]));
            }
            continue;
        }
        let Some(kind) = EVENT_KINDS.iter().position(|k| *k == ev) else {
            continue;
        };
        let u = |k: &str| r[k].as_u64().unwrap_or(0);
        let b = flat(&r["b"]).unwrap_or(0);
        let args: Vec<u64> = match ev {
            "Preempt" => vec![b, flat(&r["by"]).unwrap_or(0)],
            "Block" | "Unblock" => vec![b, u("resource")],
            "LockTake" | "LockRelease" => std::iter::once(b)
                .chain(
                    r["resources"]
                        .as_array()
                        .into_iter()
                        .flatten()
                        .filter_map(Json::as_u64),
                )
                .collect(),
            "OpStart" | "OpEnd" | "OpAbort" | "OpFault" => vec![b, u("op")],
            "StateChange" => vec![u("from"), u("to")],
            "Grab" | "Drop" | "Returned" => vec![u("target")],
            "Collision" => vec![u("with")],
            "Localized" => vec![u64::from(r["ok"] == true)],
            "Death" | "Dropout" => vec![],
            _ => vec![b],
        };
        if ev == "Collision" {
            // Recorded once per pair (the lower index); both robots' lanes show it.
            let with = u("with") as usize;
            if let Some(o) = per.get_mut(with) {
                o.events.push((t, kind, vec![robot as u64]));
            }
        }
        if let Some(d) = per.get_mut(robot) {
            d.events.push((t, kind, args));
        }
    }

    // Poses: decimated, quantized, delta coded per robot.
    let k = decimation(pose_lines.len(), robots, opts.max_poses);
    let kept = kept_records(pose_lines.len(), k);
    let frames = kept.len();
    let mut q = vec![[0i64; 3]; frames * robots];
    // The turret's angle (minor 2; 0 in older traces) moves seldom: kept as its changes.
    let mut turret = vec![0i64; frames * robots];
    for (f, &ri) in kept.iter().enumerate() {
        let (no, line) = pose_lines[ri];
        let r: Json = serde_json::from_str(line).map_err(|e| err(no, format!("not JSON: {e}")))?;
        let poses = r["poses"]
            .as_array()
            .ok_or_else(|| err(no, "a Poses record without `poses`"))?;
        if poses.len() != robots {
            return Err(err(
                no,
                format!("{} poses for a team of {robots}", poses.len()),
            ));
        }
        for (rb, p) in poses.iter().enumerate() {
            let c = |j: usize| p.get(j).and_then(Json::as_f64).map(quantize);
            turret[rb * frames + f] = c(3).unwrap_or(0);
            match (c(0), c(1), c(2)) {
                (Some(x), Some(y), Some(h)) => q[rb * frames + f] = [x, y, h],
                _ => return Err(err(no, format!("robot {rb}'s pose is not [x, y, heading]"))),
            }
        }
    }
    let times: Vec<u64> = kept.iter().map(|&i| pose_times[i]).collect();
    let mut pose_stream = Vec::with_capacity(frames * robots * 3);
    for rb in 0..robots {
        let mut last = [0i64; 3];
        for f in 0..frames {
            let p = q[rb * frames + f];
            for j in 0..3 {
                pose_stream.push(zigzag(p[j] - last[j]));
            }
            last = p;
        }
    }

    // Per robot: (frames since the last change, zigzag angle in mrad) at each change.
    let turret_streams: Vec<String> = (0..robots)
        .map(|rb| {
            let (mut stream, mut last, mut last_f) = (Vec::new(), 0i64, 0usize);
            for f in 0..frames {
                let a = turret[rb * frames + f];
                if a != last {
                    stream.extend([(f - last_f) as u64, zigzag(a - last)]);
                    (last, last_f) = (a, f);
                }
            }
            to_base64(&encode_varints(&stream))
        })
        .collect();

    let mut point_stream = Vec::new();
    let mut event_streams = Vec::with_capacity(robots);
    let mut marks: Vec<(u64, usize, usize, &[u64])> = Vec::new();
    let mut vars = Vec::with_capacity(robots);
    let mut counts = Vec::with_capacity(robots);
    for d in &mut per {
        let mut last_t = 0;
        for p in &d.points {
            point_stream.extend([p[0] - last_t, p[1], p[2], p[3]]);
            last_t = p[0];
        }
        d.events.sort_by_key(|e| e.0);
        let mut stream = Vec::with_capacity(d.events.len() * 4);
        let mut last_t = 0;
        for (t, kind, args) in &d.events {
            stream.extend([t - last_t, *kind as u64, args.len() as u64]);
            stream.extend(args.iter().copied());
            last_t = *t;
        }
        event_streams.push(to_base64(&encode_varints(&stream)));
        counts.push(json!([d.points.len(), d.events.len()]));
        vars.push(Json::Array(std::mem::take(&mut d.vars)));
    }
    let collision = EVENT_KINDS.iter().position(|k| *k == "Collision");
    for (r, d) in per.iter().enumerate() {
        for (t, kind, args) in &d.events {
            // A collision is marked once per pair, for the lower robot (as the trace has it).
            let mirrored = Some(*kind) == collision && args.first().is_some_and(|&w| w < r as u64);
            if MARK_KINDS.contains(&EVENT_KINDS[*kind]) && !mirrored {
                marks.push((*t, r, *kind, args));
            }
        }
    }
    let collisions = marks.iter().filter(|m| Some(m.2) == collision).count();
    let collision_marks = collisions <= MAX_COLLISION_MARKS;
    if !collision_marks {
        marks.retain(|m| Some(m.2) != collision);
    }
    marks.sort_by_key(|m| (m.0, m.1));
    let mut mark_stream = Vec::new();
    let mut last_t = 0;
    for (t, r, kind, args) in &marks {
        mark_stream.extend([t - last_t, *r as u64, *kind as u64, args.len() as u64]);
        mark_stream.extend(args.iter().copied());
        last_t = *t;
    }
    let dt = header["dt_ms"].as_u64().unwrap_or(100).max(1);
    let end_ms = end_ms.max(header["until_ms"].as_u64().unwrap_or(0).min(end_ms + dt));
    let pick = |k: &str| header.get(k).cloned().unwrap_or(Json::Null);
    Ok(json!({
        "program": pick("program")["name"],
        "program_path": pick("program")["path"],
        "platform": pick("platform"),
        "robots": robots,
        "dt_ms": dt,
        "end_ms": end_ms,
        "seed": pick("seed"),
        "layout": pick("layout"),
        "script": pick("script"),
        "trace_every": pick("trace_every"),
        "states": pick("states"),
        "behaviors": pick("behaviors"),
        "devices": pick("devices"),
        "ops": pick("ops"),
        "vars": pick("vars"),
        "priorities": pick("priorities"),
        "deadlines_ms": pick("deadlines_ms"),
        "scenario": pick("scenario"),
        "source": pick("source"),
        "targets": targets,
        "kinds": EVENT_KINDS,
        "poses": {
            "frames": frames,
            "decimation": k,
            "pose_records": pose_lines.len(),
            "times": to_base64(&encode_varints(&delta(&times))),
            "data": to_base64(&encode_varints(&pose_stream)),
            "turret": turret_streams,
        },
        "counts": counts,
        "points": to_base64(&encode_varints(&point_stream)),
        "events": event_streams,
        "marks": to_base64(&encode_varints(&mark_stream)),
        "collision_marks": collision_marks,
        "var_changes": vars,
    }))
}

fn delta(v: &[u64]) -> Vec<u64> {
    let mut last = 0;
    v.iter()
        .map(|&x| {
            let d = x.saturating_sub(last);
            last = x;
            d
        })
        .collect()
}

/// The page of a trace: one HTML file with its styles, scripts and data inline, and no
/// reference to anything outside it (REPLAY-2).
pub fn html_from_trace(text: &str, opts: ReplayOptions) -> Result<String, ReplayError> {
    let data = encode_trace(text, opts)?;
    Ok(page(&data))
}

/// The page around embedded data.
pub fn page(data: &Json) -> String {
    // The title is text, not markup: only letters, digits, spaces, `_` and `-` of the name.
    let name: String = data["program"]
        .as_str()
        .unwrap_or("")
        .chars()
        .filter(|c| c.is_alphanumeric() || " _-".contains(*c))
        .collect();
    // `</` inside a script element would end it; JSON allows `<\/` for it.
    let data = data.to_string().replace("</", "<\\/");
    let title = format!("{name} — mindartc replay");
    let js = JS.concat();
    // The template's markers in their order, each filled once: what is filled in (the
    // program's source text inside the data) is never searched for markers.
    let parts = [
        ("{{TITLE}}", title.as_str()),
        ("/*{{CSS}}*/", CSS),
        ("{{DATA}}", data.as_str()),
        ("/*{{JS}}*/", js.as_str()),
    ];
    let mut out = String::with_capacity(PAGE.len() + data.len() + js.len() + CSS.len());
    let mut rest = PAGE;
    for (marker, fill) in parts {
        if let Some((before, after)) = rest.split_once(marker) {
            out.push_str(before);
            out.push_str(fill);
            rest = after;
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests;
