//! The simulator's member registry: one entry per sensor, actuator, op and device it models,
//! with the name and type a platform member must have to bind to it and the function that
//! plays it. [`super::bind`] maps a platform's members to entries by name and type (any
//! platform, not only MinDART: a user's `platform MyBot { sensor sonar: real ... }` binds when
//! each member names a model with its type), and a member with no model is an error that
//! names it. The scenario keys a model reads are in [`super::scenario`]; docs/spec.md D-sim-22
//! lists the registry.

use super::bind::{SimActuator, SimDevice, SimOp, SimSensor};
use super::world::World;
use mindart_lang::ir::Value;
use mindart_lang::types::Type;

/// A sensor the simulator models: reading it is `read(world, robot)` (before dropout).
pub struct SensorModel {
    pub name: &'static str,
    pub ty: Type,
    pub sensor: SimSensor,
    pub read: fn(&mut World, usize) -> Value,
    /// What it senses, for the binding error and the docs.
    pub what: &'static str,
}

/// An actuator the simulator models, with its number of arguments.
pub struct ActuatorModel {
    pub name: &'static str,
    pub arity: usize,
    pub actuator: SimActuator,
    pub what: &'static str,
}

/// An op the simulator models, with its number of arguments.
pub struct OpModel {
    pub name: &'static str,
    pub arity: usize,
    pub op: SimOp,
    pub what: &'static str,
}

/// A device the simulator models.
pub struct DeviceModel {
    pub name: &'static str,
    pub device: SimDevice,
    pub what: &'static str,
}

/// The target sensors of robot `i` for this tick (the port rebuilds the target grid first
/// when a target moved).
fn targets(w: &mut World, i: usize) -> super::world::TargetSense {
    w.target_sense(i)
}

fn ir_front(w: &mut World, i: usize) -> Value {
    Value::Bool(targets(w, i).ir_front)
}
fn ir_left(w: &mut World, i: usize) -> Value {
    Value::Bool(targets(w, i).ir_left)
}
fn ir_right(w: &mut World, i: usize) -> Value {
    Value::Bool(targets(w, i).ir_right)
}
fn in_gripper(w: &mut World, i: usize) -> Value {
    Value::Bool(targets(w, i).in_jaws)
}
fn bump_front(w: &mut World, i: usize) -> Value {
    Value::Bool(w.robots[i].bump_front)
}
fn bump_rear(w: &mut World, i: usize) -> Value {
    Value::Bool(w.robots[i].bump_rear)
}
fn bump(w: &mut World, i: usize) -> Value {
    Value::Bool(w.robots[i].bump_front || w.robots[i].bump_rear)
}
fn holding(w: &mut World, i: usize) -> Value {
    Value::Bool(w.robots[i].holding.is_some())
}
fn sonar(w: &mut World, i: usize) -> Value {
    Value::Num(w.range_ahead(i) as f32)
}

/// Indexed by `SimSensor as usize` (the test below keeps the order).
pub const SENSORS: &[SensorModel] = &[
    SensorModel {
        name: "ir_front",
        ty: Type::Bool,
        sensor: SimSensor::IrFront,
        read: ir_front,
        what: "a free target within ir.range ahead",
    },
    SensorModel {
        name: "ir_left",
        ty: Type::Bool,
        sensor: SimSensor::IrLeft,
        read: ir_left,
        what: "a free target within ir.range to the left",
    },
    SensorModel {
        name: "ir_right",
        ty: Type::Bool,
        sensor: SimSensor::IrRight,
        read: ir_right,
        what: "a free target within ir.range to the right",
    },
    SensorModel {
        name: "bump_front",
        ty: Type::Bool,
        sensor: SimSensor::BumpFront,
        read: bump_front,
        what: "the front bumper pressed",
    },
    SensorModel {
        name: "bump_rear",
        ty: Type::Bool,
        sensor: SimSensor::BumpRear,
        read: bump_rear,
        what: "the rear bumper pressed",
    },
    SensorModel {
        name: "in_gripper",
        ty: Type::Bool,
        sensor: SimSensor::InGripper,
        read: in_gripper,
        what: "a free target between the open jaws",
    },
    SensorModel {
        name: "holding",
        ty: Type::Bool,
        sensor: SimSensor::Holding,
        read: holding,
        what: "the gripper closed on a target",
    },
    SensorModel {
        name: "bump",
        ty: Type::Bool,
        sensor: SimSensor::Bump,
        read: bump,
        what: "a contact sensor: either bumper pressed",
    },
    SensorModel {
        name: "sonar",
        ty: Type::Real,
        sensor: SimSensor::Sonar,
        read: sonar,
        what: "a range sensor: metres from the front edge to the nearest wall, obstacle or \
               robot straight ahead, at most sonar.range",
    },
];

pub const ACTUATORS: &[ActuatorModel] = &[
    ActuatorModel {
        name: "drive",
        arity: 2,
        actuator: SimActuator::Drive,
        what: "a differential drive: left and right track power in [-1, 1]",
    },
    ActuatorModel {
        name: "gripper",
        arity: 1,
        actuator: SimActuator::Gripper,
        what: "close (true) or open the gripper",
    },
    ActuatorModel {
        name: "beacon",
        arity: 1,
        actuator: SimActuator::Beacon,
        what: "the beacon light on or off",
    },
];

pub const OPS: &[OpModel] = &[
    OpModel {
        name: "localize",
        arity: 0,
        op: SimOp::Localize,
        what: "pose from the three landmarks",
    },
    OpModel {
        name: "find_beacon",
        arity: 0,
        op: SimOp::FindBeacon,
        what: "bearing of the nearest lit beacon",
    },
    OpModel {
        name: "sight_landmark",
        arity: 1,
        op: SimOp::SightLandmark,
        what: "bearing of a landmark by color",
    },
    OpModel {
        name: "landmark_size",
        arity: 1,
        op: SimOp::LandmarkSize,
        what: "apparent size of a landmark by color",
    },
    OpModel {
        name: "home_direction",
        arity: 0,
        op: SimOp::HomeDirection,
        what: "the homing direction",
    },
    OpModel {
        name: "aim_turret",
        arity: 1,
        op: SimOp::AimTurret,
        what: "turn the camera turret to an angle",
    },
    OpModel {
        name: "turn",
        arity: 1,
        op: SimOp::Turn,
        what: "turn in place by an angle",
    },
];

pub const DEVICES: &[DeviceModel] = &[
    DeviceModel {
        name: "camera",
        device: SimDevice::Camera,
        what: "the camera (no state)",
    },
    DeviceModel {
        name: "turret",
        device: SimDevice::Turret,
        what: "the camera turret (state: its angle)",
    },
];

/// The model of a sensor.
pub fn sensor(s: SimSensor) -> &'static SensorModel {
    &SENSORS[s as usize]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `SENSORS[k]` models the `k`-th `SimSensor`, and every variant has its entry.
    #[test]
    fn sensors_are_indexed_by_their_kind() {
        for (k, m) in SENSORS.iter().enumerate() {
            assert_eq!(m.sensor as usize, k, "{}", m.name);
        }
        assert_eq!(
            SENSORS.len(),
            SimSensor::Sonar as usize + 1,
            "the last variant"
        );
    }
}
