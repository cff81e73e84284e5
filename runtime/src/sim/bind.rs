//! Binding a platform's names to what the simulator implements, and [`SimPort`], the
//! [`RobotPort`] of one simulated robot for one tick: sensor reads, latched actuator commands,
//! timed ops and device save/restore.
//!
//! Knows the platform's member names and the world's sensor and op functions; must not know
//! the interpreter's scheduling (it sees only `RobotPort` calls).

use super::registry::{self, ACTUATORS, DEVICES, OPS, SENSORS};
use super::world::{ActiveOp, OpKind, World};
use crate::port::{DeviceState, OpStatus, RobotPort};
use mindart_lang::ir::{ActuatorId, DeviceId, OpId, PlatformIr, SensorId, Value};
use rand::Rng;
use std::fmt;

/// A sensor the simulator models; its entry is `registry::SENSORS[kind as usize]`, so a new
/// variant goes last (or the registry is reordered with it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SimSensor {
    IrFront,
    IrLeft,
    IrRight,
    BumpFront,
    BumpRear,
    InGripper,
    Holding,
    /// Either bumper (a contact sensor for a platform with one).
    Bump,
    /// A range sensor straight ahead.
    Sonar,
}

impl SimSensor {
    /// The platform name it binds to.
    pub fn name(self) -> &'static str {
        registry::sensor(self).name
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SimActuator {
    Drive,
    Gripper,
    Beacon,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SimOp {
    Localize,
    FindBeacon,
    SightLandmark,
    LandmarkSize,
    HomeDirection,
    AimTurret,
    Turn,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SimDevice {
    Camera,
    Turret,
}

/// The platform's ids resolved to simulator members (indexed by the IR's ids).
#[derive(Clone, Debug, PartialEq)]
pub struct Binding {
    pub sensors: Vec<SimSensor>,
    pub actuators: Vec<SimActuator>,
    pub ops: Vec<SimOp>,
    pub devices: Vec<SimDevice>,
}

/// Platform members the simulator does not implement (or implements with another shape).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BindError {
    pub problems: Vec<String>,
}

impl fmt::Display for BindError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "the simulator cannot run this platform:")?;
        for p in &self.problems {
            writeln!(f, "  - {p}")?;
        }
        let names = |v: Vec<String>| v.join(", ");
        writeln!(
            f,
            "known sensors: {}",
            names(
                SENSORS
                    .iter()
                    .map(|m| format!("{}: {}", m.name, m.ty))
                    .collect()
            )
        )?;
        writeln!(
            f,
            "known actuators: {}",
            names(
                ACTUATORS
                    .iter()
                    .map(|m| format!("{}({})", m.name, m.arity))
                    .collect()
            )
        )?;
        writeln!(
            f,
            "known devices: {}",
            names(DEVICES.iter().map(|m| m.name.to_string()).collect())
        )?;
        write!(
            f,
            "known ops: {}",
            names(
                OPS.iter()
                    .map(|m| format!("{}({})", m.name, m.arity))
                    .collect()
            )
        )
    }
}

impl std::error::Error for BindError {}

pub(crate) fn bind(platform: &PlatformIr) -> Result<Binding, BindError> {
    let mut problems = Vec::new();
    let mut b = Binding {
        sensors: Vec::new(),
        actuators: Vec::new(),
        ops: Vec::new(),
        devices: Vec::new(),
    };
    for s in &platform.sensors {
        match SENSORS.iter().find(|m| m.name == s.name) {
            Some(m) if s.ty == m.ty => b.sensors.push(m.sensor),
            Some(m) => problems.push(format!(
                "sensor `{}` must be {} ({}), not {}",
                s.name, m.ty, m.what, s.ty
            )),
            None => problems.push(format!(
                "sensor `{}: {}` has no simulator model",
                s.name, s.ty
            )),
        }
    }
    for a in &platform.actuators {
        match ACTUATORS
            .iter()
            .find(|m| m.name == a.name)
            .map(|m| (m.actuator, m.arity))
        {
            Some((k, n)) if a.params.len() == n => b.actuators.push(k),
            Some((_, n)) => problems.push(format!(
                "actuator `{}` takes {n} argument(s) in the simulator, the platform gives {}",
                a.name,
                a.params.len()
            )),
            None => problems.push(format!("actuator `{}` has no simulator model", a.name)),
        }
    }
    for d in &platform.devices {
        match DEVICES.iter().find(|m| m.name == d.name) {
            Some(m) => b.devices.push(m.device),
            None => problems.push(format!("device `{}` has no simulator model", d.name)),
        }
    }
    for o in &platform.ops {
        match OPS
            .iter()
            .find(|m| m.name == o.name)
            .map(|m| (m.op, m.arity))
        {
            Some((k, n)) if o.params.len() == n => b.ops.push(k),
            Some((_, n)) => problems.push(format!(
                "op `{}` takes {n} argument(s) in the simulator, the platform gives {}",
                o.name,
                o.params.len()
            )),
            None => problems.push(format!("op `{}` has no simulator model", o.name)),
        }
    }
    if problems.is_empty() {
        Ok(b)
    } else {
        Err(BindError { problems })
    }
}

/// One robot's body for one tick.
pub struct SimPort<'a> {
    pub(crate) world: &'a mut World,
    pub(crate) binding: &'a Binding,
    pub(crate) robot: usize,
    pub(crate) now_ms: u32,
}

impl SimPort<'_> {
    fn alive(&self) -> bool {
        self.world.is_alive(self.robot, self.now_ms)
    }

    /// The result of an op whose time is up.
    fn finish(&mut self, kind: OpKind) -> Value {
        let (w, i, now) = (&mut *self.world, self.robot, self.now_ms);
        let angle = |a: Option<f64>| a.map_or(Value::None, |a| Value::Num(a as f32));
        match kind {
            OpKind::Localize => match w.localize(i, now) {
                Some(p) => Value::Pose(p.x as f32, p.y as f32, p.theta as f32),
                None => Value::None,
            },
            OpKind::FindBeacon => angle(w.find_beacon(i, now)),
            OpKind::SightLandmark(c) => angle(w.sight_landmark(i, c, now)),
            OpKind::LandmarkSize(c) => Value::Num(w.landmark_size(i, c, now) as f32),
            OpKind::HomeDirection => angle(w.home_direction(i, now)),
            OpKind::AimTurret(_) | OpKind::Turn(_) => Value::Unit,
        }
    }
}

fn color_arg(args: &[Value]) -> u8 {
    match args.first() {
        Some(Value::Color(c)) => *c,
        Some(v) => v.as_i32().clamp(0, 255) as u8,
        None => u8::MAX,
    }
}

impl RobotPort for SimPort<'_> {
    fn read_sensor(&mut self, sensor: SensorId) -> Value {
        let Some(&s) = self.binding.sensors.get(sensor) else {
            return Value::Bool(false);
        };
        let model = registry::sensor(s);
        if !self.alive() || self.robot >= self.world.robots() {
            return Value::zero(&model.ty);
        }
        let (w, i) = (&mut *self.world, self.robot);
        if w.targets_dirty {
            w.rebuild_target_grid();
        }
        // A dropout loses the reading: a bool sensor reports false (a dropout is drawn only
        // for a true reading), a number its zero.
        match (model.read)(w, i) {
            Value::Bool(v) => Value::Bool(v && !w.dropped(i, model.name, self.now_ms)),
            _ if w.dropped(i, model.name, self.now_ms) => Value::zero(&model.ty),
            v => v,
        }
    }

    fn command(&mut self, actuator: ActuatorId, args: &[Value]) {
        let Some(&a) = self.binding.actuators.get(actuator) else {
            return;
        };
        if !self.alive() {
            return;
        }
        let Some(r) = self.world.robots.get_mut(self.robot) else {
            return;
        };
        let num = |k: usize| {
            let x = args.get(k).map_or(0.0, |v| v.as_f32() as f64);
            if x.is_finite() {
                x.clamp(-1.0, 1.0)
            } else {
                0.0
            }
        };
        match a {
            SimActuator::Drive => r.drive = (num(0), num(1)),
            SimActuator::Gripper => r.gripper_cmd = Some(args.first().is_some_and(|v| v.as_bool())),
            SimActuator::Beacon => r.beacon = args.first().is_some_and(|v| v.as_bool()),
        }
    }

    fn op_start(&mut self, op: OpId, args: &[Value], now_ms: u32, bound_ms: u32) {
        let Some(&o) = self.binding.ops.get(op) else {
            return;
        };
        let (turn_rate, servo, limit) = {
            let sc = self.world.scenario();
            (
                sc.robots.turn_rate,
                sc.camera.servo_rate,
                sc.camera.turret_limit,
            )
        };
        let Some(r) = self.world.robots.get_mut(self.robot) else {
            return;
        };
        let end = now_ms.saturating_add(bound_ms);
        let arg = |k: usize| {
            let x = args.get(k).map_or(0.0, |v| v.as_f32() as f64);
            if x.is_finite() {
                x
            } else {
                0.0
            }
        };
        let (kind, end_ms) = match o {
            SimOp::Localize => (OpKind::Localize, end),
            SimOp::FindBeacon => (OpKind::FindBeacon, end),
            SimOp::SightLandmark => (OpKind::SightLandmark(color_arg(args)), end),
            SimOp::LandmarkSize => (OpKind::LandmarkSize(color_arg(args)), end),
            SimOp::HomeDirection => (OpKind::HomeDirection, end),
            SimOp::AimTurret => {
                let goal = arg(0).clamp(-limit, limit);
                // Whole milliseconds, with 1 us of slack for the f32 argument's rounding.
                let need = ((goal - r.turret).abs() / servo * 1000.0 - 1e-3)
                    .ceil()
                    .max(0.0);
                let ms = if need.is_finite() {
                    need.min(bound_ms as f64) as u32
                } else {
                    bound_ms
                };
                (OpKind::AimTurret(goal), now_ms.saturating_add(ms))
            }
            SimOp::Turn => {
                // At most what the turn rate achieves within the bound.
                let max = turn_rate * bound_ms as f64 / 1000.0;
                let by = arg(0).clamp(-max, max);
                let need = (by.abs() / turn_rate * 1000.0 - 1e-3).ceil().max(0.0);
                let ms = if need.is_finite() {
                    need.min(bound_ms as f64) as u32
                } else {
                    bound_ms
                };
                // The op drives the tracks itself and leaves them stopped.
                r.drive = (0.0, 0.0);
                (OpKind::Turn(by), now_ms.saturating_add(ms))
            }
        };
        r.op = Some(ActiveOp {
            id: op,
            kind,
            end_ms,
        });
    }

    fn op_poll(&mut self, op: OpId, now_ms: u32) -> OpStatus {
        self.now_ms = now_ms;
        let Some(r) = self.world.robots.get(self.robot) else {
            return OpStatus::Done(Value::None);
        };
        let Some(active) = r.op else {
            return OpStatus::Done(Value::None);
        };
        if active.id != op {
            return OpStatus::Done(Value::None);
        }
        if now_ms < active.end_ms {
            return OpStatus::Running;
        }
        if let Some(r) = self.world.robots.get_mut(self.robot) {
            r.op = None;
        }
        OpStatus::Done(self.finish(active.kind))
    }

    fn op_abort(&mut self, op: OpId) {
        if let Some(r) = self.world.robots.get_mut(self.robot) {
            if let Some(a) = r.op {
                if a.id == op {
                    if matches!(a.kind, OpKind::Turn(_)) {
                        r.drive = (0.0, 0.0);
                    }
                    r.op = None;
                }
            }
        }
    }

    fn save_device(&mut self, device: DeviceId) -> DeviceState {
        match self.binding.devices.get(device) {
            Some(SimDevice::Turret) => DeviceState(self.world.turret_angle(self.robot) as f32),
            _ => DeviceState(0.0),
        }
    }

    fn restore_device(&mut self, device: DeviceId, state: DeviceState) {
        if let Some(SimDevice::Turret) = self.binding.devices.get(device) {
            let limit = self.world.scenario().camera.turret_limit;
            if let Some(r) = self.world.robots.get_mut(self.robot) {
                let a = state.0 as f64;
                r.turret = if a.is_finite() {
                    a.clamp(-limit, limit)
                } else {
                    0.0
                };
            }
        }
    }

    fn random_unit(&mut self) -> f32 {
        match self.world.rngs.get_mut(self.robot) {
            Some(r) => r.program.random::<f32>(),
            None => 0.0,
        }
    }
}
