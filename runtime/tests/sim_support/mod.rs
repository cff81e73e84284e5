//! Shared helpers of the simulator's integration tests: the MinDART platform's interface as
//! the IR gives it (mirroring `stdlib/mindart.mbl`, built by hand so these tests do not depend
//! on the front end), its ids, a bare scenario, and op driving.
#![allow(dead_code)]

use mindart_lang::ir::{ActuatorIr, DeviceIr, OpIr, PlatformIr, SensorIr, Value};
use mindart_lang::source::Span;
use mindart_lang::types::Type;
use mindart_runtime::port::{OpStatus, RobotPort};
use mindart_runtime::sim::{Binding, Layout, Scenario, World};

pub const IR_FRONT: usize = 0;
pub const IR_LEFT: usize = 1;
pub const IR_RIGHT: usize = 2;
pub const BUMP_FRONT: usize = 3;
pub const BUMP_REAR: usize = 4;
pub const IN_GRIPPER: usize = 5;
pub const HOLDING: usize = 6;

pub const DRIVE: usize = 0;
pub const GRIPPER: usize = 1;
pub const BEACON: usize = 2;

pub const CAMERA: usize = 0;
pub const TURRET: usize = 1;

pub const LOCALIZE: usize = 0;
pub const FIND_BEACON: usize = 1;
pub const SIGHT_LANDMARK: usize = 2;
pub const LANDMARK_SIZE: usize = 3;
pub const HOME_DIRECTION: usize = 4;
pub const AIM_TURRET: usize = 5;
pub const TURN: usize = 6;

pub const RED: u8 = 0;
pub const GREEN: u8 = 1;
pub const BLUE: u8 = 2;

fn op(
    name: &str,
    params: &[(&str, Type)],
    ret: Option<Type>,
    devices: &[usize],
    takes_ms: u32,
    atomic: bool,
) -> OpIr {
    OpIr {
        name: name.into(),
        params: params
            .iter()
            .map(|(n, t)| (n.to_string(), t.clone()))
            .collect(),
        ret,
        devices: devices.to_vec(),
        actuators: vec![],
        takes_ms,
        atomic,
        span: Span::default(),
    }
}

/// The interface of `platform MinDART` in `stdlib/mindart.mbl`.
pub fn mindart_platform() -> PlatformIr {
    let sensor = |n: &str| SensorIr {
        name: n.into(),
        ty: Type::Bool,
        span: Span::default(),
    };
    let actuator = |n: &str, params: &[(&str, Type)]| ActuatorIr {
        name: n.into(),
        params: params
            .iter()
            .map(|(n, t)| (n.to_string(), t.clone()))
            .collect(),
        span: Span::default(),
    };
    let opt = |t: Type| Some(Type::Option(Box::new(t)));
    PlatformIr {
        name: "MinDART".into(),
        sensors: [
            "ir_front",
            "ir_left",
            "ir_right",
            "bump_front",
            "bump_rear",
            "in_gripper",
            "holding",
        ]
        .iter()
        .map(|n| sensor(n))
        .collect(),
        actuators: vec![
            actuator("drive", &[("left", Type::Real), ("right", Type::Real)]),
            actuator("gripper", &[("closed", Type::Bool)]),
            actuator("beacon", &[("on", Type::Bool)]),
        ],
        devices: vec![
            DeviceIr {
                name: "camera".into(),
                stateful: false,
                restore_ms: 0,
                span: Span::default(),
            },
            DeviceIr {
                name: "turret".into(),
                stateful: true,
                restore_ms: 300,
                span: Span::default(),
            },
        ],
        ops: vec![
            op(
                "localize",
                &[],
                opt(Type::Pose),
                &[CAMERA, TURRET],
                5000,
                true,
            ),
            op(
                "find_beacon",
                &[],
                opt(Type::Angle),
                &[CAMERA, TURRET],
                400,
                false,
            ),
            op(
                "sight_landmark",
                &[("c", Type::Color)],
                opt(Type::Angle),
                &[CAMERA, TURRET],
                400,
                false,
            ),
            op(
                "landmark_size",
                &[("c", Type::Color)],
                Some(Type::Real),
                &[CAMERA, TURRET],
                400,
                false,
            ),
            op(
                "home_direction",
                &[],
                opt(Type::Angle),
                &[CAMERA, TURRET],
                1200,
                false,
            ),
            op(
                "aim_turret",
                &[("a", Type::Angle)],
                None,
                &[TURRET],
                300,
                false,
            ),
            op("turn", &[("by", Type::Angle)], None, &[], 3000, false),
        ],
    }
}

pub fn binding() -> Binding {
    match World::bind(&mindart_platform()) {
        Ok(b) => b,
        Err(e) => panic!("the MinDART platform must bind: {e}"),
    }
}

/// The default scenario without obstacles, noise, or targets beyond `targets`.
pub fn bare_scenario(targets: usize) -> Scenario {
    let mut s = Scenario::default_scenario();
    for (k, v) in [
        ("arena.obstacles", "[]"),
        ("camera.bearing_sigma", "0deg"),
        ("targets.count", &targets.to_string()),
    ] {
        if let Err(e) = s.set(k, v) {
            panic!("{e}");
        }
    }
    s
}

pub fn bare_world(robots: usize, targets: usize) -> World {
    World::new(&bare_scenario(targets), robots, Layout::Uniform, 1)
}

/// Start an op at `now`, step the world by 100 ms ticks until it is done; the result and the time.
pub fn run_op(
    w: &mut World,
    b: &Binding,
    robot: usize,
    op: usize,
    args: &[Value],
    now: u32,
    bound: u32,
) -> (Value, u32) {
    w.port(b, robot, now).op_start(op, args, now, bound);
    let mut t = now;
    loop {
        if let OpStatus::Done(v) = w.port(b, robot, t).op_poll(op, t) {
            return (v, t);
        }
        w.step(t, 100);
        t += 100;
        assert!(t <= now + bound + 100, "op {op} ran past its bound");
    }
}

pub fn read(w: &mut World, b: &Binding, robot: usize, sensor: usize) -> bool {
    w.port(b, robot, 0).read_sensor(sensor).as_bool()
}
