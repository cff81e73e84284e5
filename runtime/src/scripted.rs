//! Scripted-sensor mode: a [`RobotPort`] with no physics, driven by a timeline read from a small
//! TOML script, for golden traces and `mindartc run --scripted`.
//!
//! ```toml
//! seed = 7                                         # the robot's `random` stream
//! random = [0.0, 0.5]                              # the first draws; then the stream
//! until = "2s"                                     # `mindartc run --script`: ticks below this
//! tick = "100ms"                                   # ... of this length (default 100ms)
//! [[sensor]]
//! name = "ir_front"
//! at = "3s"                                        # from this time on (until the next step)
//! value = true                                     # or "fail": the read fails (D-sensor-fault)
//! [[op]]
//! name = "localize"
//! duration = "2s"                                  # default: the op's `takes` bound
//! results = ["none", [1.0, 2.0, 0.5]]              # one per completion; the last repeats
//! sets = "turret"                                  # the op leaves this device at its 1st argument
//! durations = ["300ms", "100ms"]                   # per start (k-th start); then `duration`
//! stuck = true                                     # a broken driver: never completes (D-takes)
//! [[device]]
//! name = "turret"
//! at = "4s"
//! value = 0.7                                      # a disturbance of the device's state
//! ```
//!
//! Owns the script format, its binding to a module's platform by name, and the record of what
//! the program asked of the body (commands, ops, saves and restores). Must not know the
//! interpreter's internals: it is driven only through `RobotPort`.

use crate::interp::Interp;
use crate::port::{DeviceState, OpStatus, RobotPort};
use crate::trace::VecTrace;
use mindart_lang::ir::{ActuatorId, DeviceId, Module, OpId, SensorId, Value};
use mindart_lang::types::{color_index, parse_quantity, Type};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;
use std::fmt;
use std::ops::Range;
use toml::Spanned;

/// A time in a script: an integer number of milliseconds, or a string with a unit
/// (`"3s"`, `"250ms"`, `"1.5s"`).
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum ScriptTime {
    Ms(u64),
    Text(String),
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorStep {
    pub name: Spanned<String>,
    pub at: Spanned<ScriptTime>,
    pub value: Spanned<toml::Value>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpScript {
    pub name: Spanned<String>,
    pub duration: Option<Spanned<ScriptTime>>,
    #[serde(default)]
    pub results: Vec<Spanned<toml::Value>>,
    pub sets: Option<Spanned<String>>,
    /// Per start of the op, in order: how long that run takes (capped at `takes`). Starts
    /// past the list take `duration`. Counterexamples of `mindartc verify` use it.
    #[serde(default)]
    pub durations: Vec<Spanned<ScriptTime>>,
    /// The op never completes, whatever its `takes`: a driver that breaks its contract, for
    /// tests of D-takes (the interpreter cuts it off at its bound).
    #[serde(default)]
    pub stuck: bool,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeviceStep {
    pub name: Spanned<String>,
    pub at: Spanned<ScriptTime>,
    pub value: f32,
}

/// A parsed script, not yet bound to a platform.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Script {
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub sensor: Vec<SensorStep>,
    #[serde(default)]
    pub op: Vec<OpScript>,
    #[serde(default)]
    pub device: Vec<DeviceStep>,
    /// The robot's first `random` draws, each in `[0, 1)`; later draws come from `seed`.
    #[serde(default)]
    pub random: Vec<f32>,
    /// How long `mindartc run --script` runs (ticks at `0, tick, 2 tick, ...` below it).
    pub until: Option<Spanned<ScriptTime>>,
    /// The tick length for `mindartc run --script` (default 100 ms).
    pub tick: Option<Spanned<ScriptTime>>,
}

/// A script that cannot be read or does not fit the module's platform; `span` points into the
/// script text when known.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScriptError {
    pub message: String,
    pub span: Option<Range<usize>>,
}

impl fmt::Display for ScriptError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for ScriptError {}

fn err<T>(message: String, span: Range<usize>) -> Result<T, ScriptError> {
    Err(ScriptError {
        message,
        span: Some(span),
    })
}

impl Script {
    pub fn parse(text: &str) -> Result<Script, ScriptError> {
        let s: Script = toml::from_str(text).map_err(|e| ScriptError {
            message: e.message().to_string(),
            span: e.span(),
        })?;
        if let Some(u) = s.random.iter().find(|u| !(0.0..1.0).contains(*u)) {
            return Err(ScriptError {
                message: format!("random draw {u} is not in [0, 1)"),
                span: None,
            });
        }
        Ok(s)
    }

    /// `until` in ms (None when the script does not say).
    pub fn until_ms(&self) -> Result<Option<u32>, ScriptError> {
        self.until.as_ref().map(parse_time).transpose()
    }

    /// `tick` in ms (default 100; at least 1).
    pub fn tick_ms(&self) -> Result<u32, ScriptError> {
        Ok(self
            .tick
            .as_ref()
            .map(parse_time)
            .transpose()?
            .unwrap_or(100)
            .max(1))
    }
}

fn parse_time(t: &Spanned<ScriptTime>) -> Result<u32, ScriptError> {
    let ms = match t.get_ref() {
        ScriptTime::Ms(ms) => *ms as f64,
        ScriptTime::Text(s) => {
            let s = s.trim();
            let bad = || {
                err(
                    format!("`{s}` is not a time: write e.g. \"3s\", \"250ms\", \"2min\" or 3000"),
                    t.span(),
                )
            };
            match parse_quantity(s) {
                Some((x, Type::Duration)) if x >= 0.0 && x.is_finite() => x * 1000.0,
                _ => return bad(),
            }
        }
    };
    if ms > u32::MAX as f64 {
        return err("time too large".into(), t.span());
    }
    Ok(ms.round() as u32)
}

fn quantity(v: &toml::Value, ty: &Type) -> Option<f32> {
    match v {
        toml::Value::Float(x) => Some(*x as f32),
        toml::Value::Integer(i) => Some(*i as f32),
        toml::Value::String(s) if ty.is_quantity() => {
            let s = s.trim();
            let units: &[(&str, f32)] = &[
                ("mm", 0.001),
                ("cm", 0.01),
                ("ms", 0.001),
                ("min", 60.0),
                ("h", 3600.0),
                ("deg", mindart_lang::mathf::PI / 180.0),
                ("rad", 1.0),
                ("m", 1.0),
                ("s", 1.0),
            ];
            let (num, k) = units
                .iter()
                .find_map(|(u, k)| s.strip_suffix(u).map(|n| (n, *k)))?;
            num.trim().parse::<f32>().ok().map(|x| x * k)
        }
        _ => None,
    }
}

/// A script value as a run-time value of `ty`, or `None` when it does not fit.
fn to_value(v: &toml::Value, ty: &Type) -> Option<Value> {
    Some(match ty {
        Type::Bool => Value::Bool(v.as_bool()?),
        Type::Int => Value::Int(i32::try_from(v.as_integer()?).ok()?),
        Type::Real | Type::Length | Type::Duration | Type::Angle => Value::Num(quantity(v, ty)?),
        Type::Pos | Type::Pose => {
            let a = v.as_array()?;
            let n: Vec<f32> = a
                .iter()
                .map(|x| quantity(x, &Type::Real))
                .collect::<Option<_>>()?;
            match (ty, n.as_slice()) {
                (Type::Pos, [x, y]) => Value::Pos(*x, *y),
                (Type::Pose, [x, y, t]) => Value::Pose(*x, *y, *t),
                _ => return None,
            }
        }
        Type::Color => Value::Color(color_index(v.as_str()?.trim_start_matches('#'))?),
        Type::Option(inner) => {
            if v.as_str() == Some("none") {
                Value::None
            } else {
                to_value(v, inner)?
            }
        }
        Type::Unit => Value::Unit,
        _ => return None,
    })
}

struct OpPlan {
    duration_ms: u32,
    /// Per start: its duration (then `duration_ms`).
    durations: Vec<u32>,
    results: Vec<Value>,
    sets: Option<DeviceId>,
    /// Never done (`OpScript::stuck`).
    stuck: bool,
}

/// One command the program latched.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CommandRecord {
    pub t_ms: u32,
    pub actuator: ActuatorId,
    pub args: Vec<Value>,
}

/// A port answering from a script. Call [`ScriptedPort::set_time`] before each tick.
pub struct ScriptedPort {
    now: u32,
    /// Sensor steps sorted by time (stable: file order among equal times).
    /// `None`: from then on the sensor's reads fail.
    sensor_steps: Vec<(u32, SensorId, Option<Value>)>,
    next_sensor: usize,
    device_steps: Vec<(u32, DeviceId, f32)>,
    next_device: usize,
    sensors: Vec<Value>,
    /// Sensors whose reads fail (a script step `value = "fail"`, until the next step).
    failing: Vec<bool>,
    devices: Vec<DeviceState>,
    plans: Vec<OpPlan>,
    ret_zero: Vec<Value>,
    completions: Vec<usize>,
    starts: Vec<usize>,
    random: Vec<f32>,
    next_random: usize,
    /// The op in progress: `(op, done at, first argument)`.
    active: Option<(OpId, u32, f32)>,
    rng: ChaCha8Rng,
    /// Whether to keep every command in `commands` (off for benchmarks).
    pub record: bool,
    pub commands: Vec<CommandRecord>,
    /// The command in force per actuator (D-18).
    pub latched: Vec<Vec<Value>>,
    pub op_starts: u64,
    pub op_aborts: u64,
    pub saves: u64,
    pub restores: u64,
}

impl ScriptedPort {
    /// Binds `script` to the module's platform by name.
    pub fn new(module: &Module, script: &Script) -> Result<ScriptedPort, ScriptError> {
        let p = &module.platform;
        let mut sensor_steps = Vec::new();
        for s in &script.sensor {
            let Some(id) = p.sensors.iter().position(|x| x.name == *s.name.get_ref()) else {
                return err(
                    format!("the platform has no sensor `{}`", s.name.get_ref()),
                    s.name.span(),
                );
            };
            let ty = &p.sensors[id].ty;
            let fails = s.value.get_ref().as_str() == Some("fail");
            let Some(v) = to_value(s.value.get_ref(), ty)
                .map(Some)
                .or(fails.then_some(None))
            else {
                return err(
                    format!(
                        "this value does not fit sensor `{}` of type {ty}",
                        s.name.get_ref()
                    ),
                    s.value.span(),
                );
            };
            sensor_steps.push((parse_time(&s.at)?, id, v));
        }
        sensor_steps.sort_by_key(|s| s.0);
        let find_device = |name: &Spanned<String>| {
            p.devices
                .iter()
                .position(|d| d.name == *name.get_ref())
                .ok_or_else(|| ScriptError {
                    message: format!("the platform has no device `{}`", name.get_ref()),
                    span: Some(name.span()),
                })
        };
        let mut device_steps = Vec::new();
        for d in &script.device {
            device_steps.push((parse_time(&d.at)?, find_device(&d.name)?, d.value));
        }
        device_steps.sort_by_key(|s| s.0);
        let mut plans: Vec<OpPlan> = p
            .ops
            .iter()
            .map(|o| OpPlan {
                duration_ms: o.takes_ms,
                durations: Vec::new(),
                results: Vec::new(),
                sets: None,
                stuck: false,
            })
            .collect();
        for o in &script.op {
            let Some(id) = p.ops.iter().position(|x| x.name == *o.name.get_ref()) else {
                return err(
                    format!("the platform has no op `{}`", o.name.get_ref()),
                    o.name.span(),
                );
            };
            let ir = &p.ops[id];
            let plan = &mut plans[id];
            if let Some(d) = &o.duration {
                let d = parse_time(d)?;
                // the port keeps the op's contract: done by its `takes` bound
                plan.duration_ms = if ir.takes_ms > 0 {
                    d.min(ir.takes_ms)
                } else {
                    d
                };
            }
            for d in &o.durations {
                let d = parse_time(d)?;
                plan.durations.push(if ir.takes_ms > 0 {
                    d.min(ir.takes_ms)
                } else {
                    d
                });
            }
            let ret = ir.ret.clone().unwrap_or(Type::Unit);
            for r in &o.results {
                let Some(v) = to_value(r.get_ref(), &ret) else {
                    return err(
                        format!("this result does not fit op `{}` returning {ret}", ir.name),
                        r.span(),
                    );
                };
                plan.results.push(v);
            }
            if let Some(s) = &o.sets {
                plan.sets = Some(find_device(s)?);
            }
            plan.stuck = o.stuck;
        }
        Ok(ScriptedPort {
            now: 0,
            sensor_steps,
            next_sensor: 0,
            device_steps,
            next_device: 0,
            sensors: p.sensors.iter().map(|s| Value::zero(&s.ty)).collect(),
            failing: vec![false; p.sensors.len()],
            devices: vec![DeviceState::default(); p.devices.len()],
            ret_zero: p
                .ops
                .iter()
                .map(|o| o.ret.as_ref().map_or(Value::Unit, Value::zero))
                .collect(),
            completions: vec![0; plans.len()],
            starts: vec![0; plans.len()],
            plans,
            random: script.random.clone(),
            next_random: 0,
            active: None,
            rng: ChaCha8Rng::seed_from_u64(script.seed),
            record: true,
            commands: Vec::new(),
            latched: p
                .actuators
                .iter()
                .map(|a| Vec::with_capacity(a.params.len()))
                .collect(),
            op_starts: 0,
            op_aborts: 0,
            saves: 0,
            restores: 0,
        })
    }

    /// Parses and binds a TOML script.
    pub fn from_toml(module: &Module, text: &str) -> Result<ScriptedPort, ScriptError> {
        ScriptedPort::new(module, &Script::parse(text)?)
    }

    /// Advances the timeline to `now_ms`: every sensor and device step due by then applies.
    pub fn set_time(&mut self, now_ms: u32) {
        self.now = now_ms;
        while let Some(&(t, id, v)) = self.sensor_steps.get(self.next_sensor) {
            if t > now_ms {
                break;
            }
            match v {
                Some(v) => {
                    self.sensors[id] = v;
                    self.failing[id] = false;
                }
                None => self.failing[id] = true,
            }
            self.next_sensor += 1;
        }
        while let Some(&(t, id, v)) = self.device_steps.get(self.next_device) {
            if t > now_ms {
                break;
            }
            self.devices[id] = DeviceState(v);
            self.next_device += 1;
        }
    }

    /// A device's current state.
    pub fn device(&self, device: DeviceId) -> DeviceState {
        self.devices.get(device).copied().unwrap_or_default()
    }

    /// Sets a sensor directly (for tests and property drivers that make their own histories).
    pub fn set_sensor(&mut self, sensor: SensorId, value: Value) {
        if let Some(s) = self.sensors.get_mut(sensor) {
            *s = value;
        }
    }
}

impl RobotPort for ScriptedPort {
    fn read_sensor(&mut self, sensor: SensorId) -> Value {
        if sensor < self.sensors.len() {
            self.sensors[sensor]
        } else {
            Value::Unit
        }
    }

    fn try_read_sensor(&mut self, sensor: SensorId) -> Option<Value> {
        if self.failing.get(sensor).copied().unwrap_or(false) {
            None
        } else {
            Some(self.read_sensor(sensor))
        }
    }

    fn command(&mut self, actuator: ActuatorId, args: &[Value]) {
        if let Some(l) = self.latched.get_mut(actuator) {
            l.clear();
            l.extend_from_slice(args);
        }
        if self.record {
            self.commands.push(CommandRecord {
                t_ms: self.now,
                actuator,
                args: args.to_vec(),
            });
        }
    }

    fn op_start(&mut self, op: OpId, args: &[Value], now_ms: u32, bound_ms: u32) {
        self.op_starts += 1;
        let k = self.starts.get(op).copied().unwrap_or(0);
        if let Some(n) = self.starts.get_mut(op) {
            *n += 1;
        }
        let d = self.plans.get(op).map_or(bound_ms, |p| {
            p.durations.get(k).copied().unwrap_or(p.duration_ms)
        });
        let first = args.first().map_or(0.0, |a| a.as_f32());
        self.active = Some((op, now_ms.saturating_add(d), first));
    }

    fn op_poll(&mut self, op: OpId, now_ms: u32) -> OpStatus {
        match self.active {
            Some((a, done, first)) if a == op => {
                if now_ms < done || self.plans.get(op).is_some_and(|p| p.stuck) {
                    return OpStatus::Running;
                }
                self.active = None;
                let Some(plan) = self.plans.get(op) else {
                    return OpStatus::Done(Value::Unit);
                };
                let k = self.completions[op];
                self.completions[op] += 1;
                let v = match plan.results.get(k).or(plan.results.last()) {
                    Some(v) => *v,
                    None => self.ret_zero[op],
                };
                if let Some(d) = plan.sets {
                    self.devices[d] = DeviceState(first);
                }
                OpStatus::Done(v)
            }
            // polled without a start: the op has nothing to do
            _ => OpStatus::Done(self.ret_zero.get(op).copied().unwrap_or(Value::Unit)),
        }
    }

    fn op_abort(&mut self, op: OpId) {
        if matches!(self.active, Some((a, _, _)) if a == op) {
            self.active = None;
        }
        self.op_aborts += 1;
    }

    fn save_device(&mut self, device: DeviceId) -> DeviceState {
        self.saves += 1;
        self.device(device)
    }

    fn restore_device(&mut self, device: DeviceId, state: DeviceState) {
        self.restores += 1;
        if let Some(d) = self.devices.get_mut(device) {
            *d = state;
        }
    }

    fn random_unit(&mut self) -> f32 {
        if let Some(&u) = self.random.get(self.next_random) {
            self.next_random += 1;
            return u;
        }
        self.rng.random::<f32>()
    }
}

/// [`run_scripted`] at the module's own tick (`Module::tick_ms`, rule H-time): the `dt` its
/// blocking bounds are counted in.
pub fn run_scripted_at_tick<'m>(
    module: &'m Module,
    script: &Script,
    until_ms: u32,
    robot: u32,
) -> Result<(Interp<'m>, ScriptedPort, VecTrace), ScriptError> {
    run_scripted(module, script, until_ms, module.tick_ms, robot)
}

/// Runs `module` on one scripted robot for ticks `0, dt, 2dt, ...` below `until_ms`, recording
/// the trace.
pub fn run_scripted<'m>(
    module: &'m Module,
    script: &Script,
    until_ms: u32,
    dt_ms: u32,
    robot: u32,
) -> Result<(Interp<'m>, ScriptedPort, VecTrace), ScriptError> {
    let mut port = ScriptedPort::new(module, script)?;
    let mut interp = Interp::new(module);
    let mut trace = VecTrace::new(robot);
    let dt = dt_ms.max(1);
    let mut now = 0u32;
    while now < until_ms {
        port.set_time(now);
        interp.tick(&mut port, now, dt, &mut trace);
        now = match now.checked_add(dt) {
            Some(n) => n,
            None => break,
        };
    }
    Ok((interp, port, trace))
}
