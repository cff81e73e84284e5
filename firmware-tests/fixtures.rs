//! Hand-built IR modules for the emitter's tests: programs written directly against the IR
//! types, so the emitter is exercised independently of the parser, checker and lowering.
//! Shared (by `#[path]`) between `firmware-tests/build.rs` and `mindart-lang`'s emit tests.

#[path = "exprgen.rs"]
pub mod exprgen;

use mindart_lang::check::{Builtin, StackMethod};
use mindart_lang::ir::*;
use mindart_lang::source::Span;
use mindart_lang::syntax::ast::Protocol;
use mindart_lang::types::Type;

fn c(v: Value, ty: Type) -> Expr {
    Expr::constant(v, ty)
}
fn num(x: f32) -> Expr {
    c(Value::Num(x), Type::Real)
}
fn secs(x: f32) -> Expr {
    c(Value::Num(x), Type::Duration)
}
fn e(kind: ExprKind, ty: Type) -> Expr {
    Expr { kind, ty }
}
fn opt(t: Type) -> Type {
    Type::Option(Box::new(t))
}

fn behavior(
    name: &str,
    priority: u32,
    trigger: Trigger,
    locals: Vec<LocalIr>,
    code: Vec<Instr>,
) -> BehaviorIr {
    let n = code.len();
    BehaviorIr {
        name: name.into(),
        priority,
        trigger,
        deadline_ms: None,
        preserves: vec![],
        locals,
        spans: vec![Span::default(); n],
        held: vec![vec![]; n],
        code,
        sections: vec![],
        devices_used: vec![],
        devices_locked: vec![],
        actuators_used: vec![],
        wcet: Bound::Unbounded,
        span: Span::default(),
        name_span: Span::default(),
        priority_span: Span::default(),
        deadline_span: None,
    }
}

/// A two-sensor, two-device cut of the MinDART platform.
pub fn platform() -> PlatformIr {
    PlatformIr {
        name: "MiniDART".into(),
        sensors: vec![
            SensorIr {
                name: "ir_front".into(),
                ty: Type::Bool,
                span: Span::default(),
            },
            SensorIr {
                name: "bump_front".into(),
                ty: Type::Bool,
                span: Span::default(),
            },
        ],
        actuators: vec![
            ActuatorIr {
                name: "drive".into(),
                params: vec![("left".into(), Type::Real), ("right".into(), Type::Real)],
                span: Span::default(),
            },
            ActuatorIr {
                name: "gripper".into(),
                params: vec![("closed".into(), Type::Bool)],
                span: Span::default(),
            },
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
            OpIr {
                name: "localize".into(),
                params: vec![],
                ret: Some(opt(Type::Pose)),
                devices: vec![0, 1],
                actuators: vec![],
                takes_ms: 500,
                atomic: true,
                span: Span::default(),
            },
            OpIr {
                name: "aim_turret".into(),
                params: vec![("a".into(), Type::Angle)],
                ret: None,
                devices: vec![1],
                actuators: vec![],
                takes_ms: 300,
                atomic: false,
                span: Span::default(),
            },
        ],
    }
}

/// `Mini`: detect / orient (lock, atomic op, preserves) / wander (random `for`, a non-atomic op)
/// in one state, a timed back-off and `goto` in the other.
pub fn mini() -> Module {
    let fix = Place::Var(1);
    let seen = Place::Var(0);
    let count = Place::Var(2);
    let detect = behavior(
        "Detect",
        3,
        Trigger::When(e(ExprKind::Sensor(0), Type::Bool)),
        vec![],
        vec![
            Instr::Command {
                actuator: 0,
                // an int passed for a real parameter: lowering would insert this widening
                // (D-11), and the emitter and interpreter both rely on it being explicit.
                args: vec![
                    e(
                        ExprKind::Convert(Conv::Widen, Box::new(c(Value::Int(0), Type::Int))),
                        Type::Real,
                    ),
                    num(0.0),
                ],
            },
            Instr::Assign {
                place: count,
                value: e(
                    ExprKind::Binary(
                        BinOp::Add,
                        Box::new(e(ExprKind::Var(2), Type::Int)),
                        Box::new(c(Value::Int(1), Type::Int)),
                    ),
                    Type::Int,
                ),
            },
            Instr::Goto { state: 1 },
        ],
    );
    let mut orient = behavior(
        "Orient",
        2,
        Trigger::Every {
            period: e(ExprKind::Param(0), Type::Duration),
            when: Some(e(
                ExprKind::Unary(
                    UnOp::Not,
                    Box::new(e(ExprKind::Stack(StackMethod::Full, seen), Type::Bool)),
                ),
                Type::Bool,
            )),
        },
        vec![LocalIr {
            name: "p".into(),
            ty: Type::Pose,
        }],
        vec![
            Instr::Lock {
                resources: vec![0, 1],
            },
            Instr::Call {
                op: 0,
                args: vec![],
                dest: Some(fix),
            },
            Instr::Unlock {
                resources: vec![0, 1],
            },
            Instr::BranchSome {
                value: e(ExprKind::Var(1), opt(Type::Pose)),
                bind: 0,
                some: 4,
                none: 6,
            },
            Instr::Push {
                stack: seen,
                value: e(
                    ExprKind::Tuple(vec![
                        e(
                            ExprKind::Field(Box::new(e(ExprKind::Local(0), Type::Pose)), Field::X),
                            Type::Length,
                        ),
                        e(
                            ExprKind::Field(Box::new(e(ExprKind::Local(0), Type::Pose)), Field::Y),
                            Type::Length,
                        ),
                    ]),
                    Type::Pos,
                ),
            },
            Instr::Jump { target: 6 },
            Instr::End,
        ],
    );
    orient.preserves = vec![1];
    let wander = behavior(
        "Wander",
        1,
        Trigger::Always,
        vec![],
        vec![
            Instr::CommandFor {
                actuator: 0,
                args: vec![num(0.8), num(0.8)],
                duration: e(
                    ExprKind::Builtin(Builtin::Random, vec![secs(0.5), secs(1.5)]),
                    Type::Duration,
                ),
            },
            Instr::Lock { resources: vec![1] },
            Instr::Call {
                op: 1,
                args: vec![c(Value::Num(0.5), Type::Angle)],
                dest: None,
            },
            Instr::Unlock { resources: vec![1] },
            Instr::Branch {
                cond: e(
                    ExprKind::Binary(
                        BinOp::Lt,
                        Box::new(e(
                            ExprKind::Builtin(
                                Builtin::Random,
                                vec![c(Value::Int(0), Type::Int), c(Value::Int(4), Type::Int)],
                            ),
                            Type::Int,
                        )),
                        Box::new(c(Value::Int(1), Type::Int)),
                    ),
                    Type::Bool,
                ),
                then: 5,
                els: 6,
            },
            Instr::Command {
                actuator: 1,
                args: vec![c(Value::Bool(true), Type::Bool)],
            },
            Instr::End,
        ],
    );
    let back = behavior(
        "Back",
        1,
        Trigger::Always,
        vec![],
        vec![
            Instr::CommandFor {
                actuator: 0,
                args: vec![num(-0.5), num(-0.5)],
                duration: secs(1.0),
            },
            Instr::Wait {
                duration: secs(0.2),
            },
            Instr::Pop {
                stack: seen,
                dest: None,
            },
            Instr::Goto { state: 0 },
        ],
    );
    let avoid = behavior(
        "Avoid",
        2,
        Trigger::When(e(ExprKind::Sensor(1), Type::Bool)),
        vec![],
        vec![
            Instr::CommandFor {
                actuator: 0,
                args: vec![num(-0.6), num(-0.2)],
                duration: secs(0.3),
            },
            Instr::WaitUntil {
                cond: e(
                    ExprKind::Unary(UnOp::Not, Box::new(e(ExprKind::Sensor(1), Type::Bool))),
                    Type::Bool,
                ),
            },
            Instr::End,
        ],
    );
    Module {
        name: "Mini".into(),
        platform: platform(),
        params: vec![ParamIr {
            name: "revisit".into(),
            ty: Type::Duration,
            value: Value::Num(2.0),
            origin: ParamOrigin::Program,
            span: Span::default(),
        }],
        vars: vec![
            VarIr {
                name: "seen".into(),
                ty: Type::Stack(Box::new(Type::Pos), 3),
                init: Value::Unit,
                span: Span::default(),
            },
            VarIr {
                name: "fix".into(),
                ty: opt(Type::Pose),
                init: Value::None,
                span: Span::default(),
            },
            VarIr {
                name: "count".into(),
                ty: Type::Int,
                init: Value::Int(0),
                span: Span::default(),
            },
        ],
        resources: vec![
            ResourceIr {
                device: 0,
                protocol: Protocol::Ceiling,
                span: None,
            },
            ResourceIr {
                device: 1,
                protocol: Protocol::Inherit,
                span: None,
            },
        ],
        states: vec![
            StateIr {
                name: "Search".into(),
                initial: true,
                behaviors: vec![detect, orient, wander],
                ceilings: vec![Some(2), Some(2)],
                span: Span::default(),
            },
            StateIr {
                name: "Grab".into(),
                initial: false,
                behaviors: vec![back, avoid],
                ceilings: vec![None, None],
                span: Span::default(),
            },
        ],
        initial: 0,
        span: Span::default(),
        folded_params: vec![],
        tick_ms: 100,
    }
}

/// `Mini` with one timing changed (`Back` backs off 1.1 s instead of 1 s): a different
/// program, whose trace must not match `Mini`'s (the comparison can fail).
pub fn mini_altered() -> Module {
    let mut m = mini();
    if let Some(Instr::CommandFor { duration, .. }) = m.states[1].behaviors[0].code.get_mut(0) {
        *duration = secs(1.1);
    }
    m.name = "MiniAltered".into();
    m
}

/// Where a test program comes from.
pub enum Origin {
    Fixture(fn() -> Module),
    /// An `.mbl` file (checked, lowered and analysed at build time and again at test time).
    File(std::path::PathBuf),
    /// `analysis::gen::generate_program(seed, size)`.
    Generated(u64, usize),
    /// `exprgen::program(seed, n)`: constant expressions folded and run, random draws.
    Exprs(u64, usize),
}

/// Seeds of the generated programs emitted at build time (generated programs are not known
/// then otherwise).
pub const GENERATED: &[(u64, usize)] = &[
    (1, 6),
    (2, 6),
    (3, 8),
    (5, 8),
    (8, 10),
    (13, 10),
    (21, 12),
    (34, 12),
];

fn mbl_files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = rd.filter_map(|e| e.ok()).map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            mbl_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "mbl") {
            out.push(p);
        }
    }
}

/// Every test program: the hand-built fixtures, every `.mbl` under `examples`, the generated
/// ones; named for use as Rust module names. Programs that do not check clean are dropped by
/// [`load`].
pub fn all_programs(examples: &std::path::Path) -> Vec<(String, Origin)> {
    let mut v: Vec<(String, Origin)> = vec![
        ("mini".into(), Origin::Fixture(mini)),
        ("mini_altered".into(), Origin::Fixture(mini_altered)),
    ];
    let mut files = Vec::new();
    mbl_files(examples, &mut files);
    for f in files {
        let stem = f
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        let name: String = stem
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() {
                    c.to_ascii_lowercase()
                } else {
                    '_'
                }
            })
            .collect();
        v.push((format!("ex_{name}"), Origin::File(f)));
    }
    for &(seed, size) in GENERATED {
        v.push((format!("gen_{seed}_{size}"), Origin::Generated(seed, size)));
    }
    for &(seed, n) in exprgen::EXPR_PROGRAMS {
        v.push((format!("exprs_{seed}"), Origin::Exprs(seed, n)));
    }
    v
}

/// The IR of a program that checks clean (no errors from the checker, lowering or analysis).
pub fn load(origin: &Origin) -> Option<(Module, mindart_lang::source::SourceMap)> {
    let comp = match origin {
        Origin::Fixture(f) => return Some((f(), mindart_lang::source::SourceMap::new())),
        Origin::File(p) => mindart_lang::check::check_path(p).ok()?,
        Origin::Generated(seed, size) => {
            let src = mindart_lang::analysis::gen::generate_program(*seed, *size);
            mindart_lang::check::check_str(&format!("gen_{seed}_{size}.mbl"), &src)
        }
        Origin::Exprs(seed, n) => {
            let (src, _) = exprgen::program(*seed, *n);
            mindart_lang::check::check_str(&format!("exprs_{seed}.mbl"), &src)
        }
    };
    let checked = comp.checked?;
    let mut sources = comp.sources;
    let module = mindart_lang::ir::lower::lower(&checked, &mut sources, &[]).ok()?;
    // Examples must pass the hazard analysis too; generated programs are emitted even with
    // hazards (their dynamic semantics is defined all the same: blocking, deadlock ...), which
    // is what makes them good differential tests.
    if matches!(origin, Origin::File(_)) && mindart_lang::analysis::analyze(&module).has_errors() {
        return None;
    }
    Some((module, sources))
}
