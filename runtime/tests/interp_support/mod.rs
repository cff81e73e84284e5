//! Hand-built IR for the interpreter's tests (the pipeline from MBL source is exercised once
//! lowering lands): a MinDART-shaped platform and small builders for behaviors and states.
#![allow(dead_code)]

use mindart_lang::check::Builtin;
use mindart_lang::ir::*;
use mindart_lang::source::Span;
use mindart_lang::syntax::ast::Protocol;
use mindart_lang::types::Type;
use mindart_runtime::scripted::{run_scripted, Script};
use mindart_runtime::trace::VecTrace;

pub const IR_FRONT: SensorId = 0;
pub const IR_LEFT: SensorId = 1;
pub const IR_RIGHT: SensorId = 2;
pub const BUMP_FRONT: SensorId = 3;
pub const BUMP_REAR: SensorId = 4;

pub const DRIVE: ActuatorId = 0;
pub const GRIPPER: ActuatorId = 1;

pub const CAMERA: DeviceId = 0;
pub const TURRET: DeviceId = 1;

pub const LOCALIZE: OpId = 0;
pub const FIND_BEACON: OpId = 1;
pub const AIM_TURRET: OpId = 2;
pub const TURN: OpId = 3;

fn sp() -> Span {
    Span::default()
}

pub fn platform() -> PlatformIr {
    let sensor = |name: &str| SensorIr {
        name: name.into(),
        ty: Type::Bool,
        span: sp(),
    };
    let op = |name: &str,
              params: Vec<(String, Type)>,
              ret: Option<Type>,
              devices: Vec<DeviceId>,
              takes_ms,
              atomic| OpIr {
        name: name.into(),
        params,
        ret,
        devices,
        actuators: vec![],
        takes_ms,
        atomic,
        span: sp(),
    };
    PlatformIr {
        name: "MinDART".into(),
        sensors: ["ir_front", "ir_left", "ir_right", "bump_front", "bump_rear"]
            .iter()
            .map(|n| sensor(n))
            .collect(),
        actuators: vec![
            ActuatorIr {
                name: "drive".into(),
                params: vec![("left".into(), Type::Real), ("right".into(), Type::Real)],
                span: sp(),
            },
            ActuatorIr {
                name: "gripper".into(),
                params: vec![("closed".into(), Type::Bool)],
                span: sp(),
            },
        ],
        devices: vec![
            DeviceIr {
                name: "camera".into(),
                stateful: false,
                restore_ms: 0,
                span: sp(),
            },
            DeviceIr {
                name: "turret".into(),
                stateful: true,
                restore_ms: 300,
                span: sp(),
            },
        ],
        ops: vec![
            op(
                "localize",
                vec![],
                Some(Type::Option(Box::new(Type::Pose))),
                vec![CAMERA, TURRET],
                5000,
                true,
            ),
            op(
                "find_beacon",
                vec![],
                Some(Type::Option(Box::new(Type::Angle))),
                vec![CAMERA, TURRET],
                400,
                false,
            ),
            op(
                "aim_turret",
                vec![("a".into(), Type::Angle)],
                None,
                vec![TURRET],
                300,
                false,
            ),
            op(
                "turn",
                vec![("by".into(), Type::Angle)],
                None,
                vec![],
                3000,
                false,
            ),
        ],
    }
}

// ---- expressions ----

pub fn c(v: Value, ty: Type) -> Expr {
    Expr::constant(v, ty)
}
pub fn t() -> Expr {
    c(Value::Bool(true), Type::Bool)
}
pub fn f() -> Expr {
    c(Value::Bool(false), Type::Bool)
}
pub fn num(x: f32) -> Expr {
    c(Value::Num(x), Type::Real)
}
pub fn int(i: i32) -> Expr {
    c(Value::Int(i), Type::Int)
}
/// A duration literal in ms (stored as seconds, like MBL).
pub fn ms(x: u32) -> Expr {
    c(Value::Num(x as f32 / 1000.0), Type::Duration)
}
pub fn sensor(i: SensorId) -> Expr {
    Expr {
        kind: ExprKind::Sensor(i),
        ty: Type::Bool,
    }
}
pub fn var(i: VarId, ty: Type) -> Expr {
    Expr {
        kind: ExprKind::Var(i),
        ty,
    }
}
pub fn local(i: LocalId, ty: Type) -> Expr {
    Expr {
        kind: ExprKind::Local(i),
        ty,
    }
}
/// `e` (an int) widened to a real, as lowering makes every int→real conversion explicit.
pub fn widen(e: Expr) -> Expr {
    Expr {
        kind: ExprKind::Convert(Conv::Widen, Box::new(e)),
        ty: Type::Real,
    }
}
pub fn bin(op: BinOp, a: Expr, b: Expr) -> Expr {
    let ty = match op {
        BinOp::Add | BinOp::Sub | BinOp::Mul | BinOp::Div => a.ty.clone(),
        _ => Type::Bool,
    };
    Expr {
        kind: ExprKind::Binary(op, Box::new(a), Box::new(b)),
        ty,
    }
}
pub fn builtin(b: Builtin, args: Vec<Expr>, ty: Type) -> Expr {
    Expr {
        kind: ExprKind::Builtin(b, args),
        ty,
    }
}

// ---- instructions ----

pub fn drive(l: f32, r: f32) -> Instr {
    Instr::Command {
        actuator: DRIVE,
        args: vec![num(l), num(r)],
    }
}
pub fn drive_for(l: f32, r: f32, d: u32) -> Instr {
    Instr::CommandFor {
        actuator: DRIVE,
        args: vec![num(l), num(r)],
        duration: ms(d),
    }
}
pub fn wait(d: u32) -> Instr {
    Instr::Wait { duration: ms(d) }
}
pub fn call(op: OpId, args: Vec<Expr>) -> Instr {
    Instr::Call {
        op,
        args,
        dest: None,
    }
}
pub fn lock(r: &[DeviceId]) -> Instr {
    Instr::Lock {
        resources: r.to_vec(),
    }
}
pub fn unlock(r: &[DeviceId]) -> Instr {
    Instr::Unlock {
        resources: r.to_vec(),
    }
}

// ---- behaviors, states, modules ----

pub fn behavior(name: &str, priority: u32, trigger: Trigger, mut code: Vec<Instr>) -> BehaviorIr {
    if !matches!(code.last(), Some(Instr::End | Instr::Goto { .. })) {
        code.push(Instr::End);
    }
    let n = code.len();
    BehaviorIr {
        name: name.into(),
        priority,
        trigger,
        deadline_ms: None,
        preserves: vec![],
        locals: vec![],
        spans: vec![sp(); n],
        held: vec![vec![]; n],
        sections: vec![],
        devices_used: vec![],
        devices_locked: vec![],
        actuators_used: vec![],
        wcet: Bound::Unbounded,
        code,
        span: sp(),
        name_span: sp(),
        priority_span: sp(),
        deadline_span: None,
    }
}

pub fn when(e: Expr) -> Trigger {
    Trigger::When(e)
}

pub fn state(name: &str, behaviors: Vec<BehaviorIr>) -> StateIr {
    let n_dev = platform().devices.len();
    let mut ceilings: Vec<Option<u32>> = vec![None; n_dev];
    for b in &behaviors {
        for i in &b.code {
            if let Instr::Lock { resources } = i {
                for &r in resources {
                    ceilings[r] = Some(ceilings[r].map_or(b.priority, |c| c.max(b.priority)));
                }
            }
        }
    }
    StateIr {
        name: name.into(),
        initial: false,
        behaviors,
        ceilings,
        span: sp(),
    }
}

pub fn module(mut states: Vec<StateIr>, protocols: &[Protocol], vars: Vec<VarIr>) -> Module {
    if let Some(s) = states.first_mut() {
        s.initial = true;
    }
    let platform = platform();
    let resources = (0..platform.devices.len())
        .map(|d| ResourceIr {
            device: d,
            protocol: protocols.get(d).copied().unwrap_or(Protocol::None),
            span: None,
        })
        .collect();
    Module {
        name: "Test".into(),
        platform,
        params: vec![],
        vars,
        resources,
        states,
        initial: 0,
        span: sp(),
        folded_params: vec![],
        tick_ms: 100,
    }
}

pub fn var_decl(name: &str, ty: Type) -> VarIr {
    VarIr {
        name: name.into(),
        init: Value::zero(&ty),
        ty,
        span: sp(),
    }
}

/// Runs a module on a scripted robot and returns its trace.
pub fn run(m: &Module, script: &str, until_ms: u32) -> VecTrace {
    let script = Script::parse(script).expect("test script parses");
    let (_, _, trace) = run_scripted(m, &script, until_ms, 100, 0).expect("test script binds");
    trace
}

/// MBL source through the pipeline (parse, check, lower): the module, or the diagnostics'
/// codes when it does not check.
pub fn compile(name: &str, src: &str) -> Result<Module, Vec<String>> {
    let mut comp = mindart_lang::check::check_str(name, src);
    let codes = |ds: &[mindart_lang::diag::Diagnostic]| {
        ds.iter()
            .filter(|d| d.is_error())
            .map(|d| d.code.to_string())
            .collect::<Vec<_>>()
    };
    let Some(checked) = comp.checked.take() else {
        return Err(codes(&comp.diagnostics));
    };
    mindart_lang::ir::lower::lower(&checked, &mut comp.sources, &[]).map_err(|ds| codes(&ds))
}

/// The forager example, lowered.
pub fn forager() -> Module {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/forager.mbl"
    ))
    .expect("examples/forager.mbl is readable");
    compile("examples/forager.mbl", &src).expect("the forager checks")
}
