//! Values and storage: rules D-arith, D-builtin, D-random, D-stack, and the scripted port's
//! script errors.

mod interp_support;

use interp_support::*;
use mindart_lang::check::{Builtin, StackMethod};
use mindart_lang::ir::*;
use mindart_lang::types::Type;
use mindart_runtime::interp::Interp;
use mindart_runtime::scripted::{Script, ScriptedPort};
use mindart_runtime::trace::NoTrace;
use proptest::prelude::*;

/// Runs one `always` behavior whose code assigns `exprs[i]` to var `i`; returns the vars after
/// the first tick.
fn eval_all(exprs: Vec<Expr>, seed: u64) -> Vec<Value> {
    let vars = exprs
        .iter()
        .enumerate()
        .map(|(i, e)| var_decl(&format!("v{i}"), e.ty.clone()))
        .collect();
    let code = exprs
        .into_iter()
        .enumerate()
        .map(|(i, e)| Instr::Assign {
            place: Place::Var(i),
            value: e,
        })
        .collect();
    let m = module(
        vec![state("S", vec![behavior("B", 1, Trigger::Always, code)])],
        &[],
        vars,
    );
    let mut port = ScriptedPort::new(
        &m,
        &Script {
            seed,
            ..Script::default()
        },
    )
    .unwrap();
    let mut interp = Interp::new(&m);
    interp.tick(&mut port, 0, 100, &mut NoTrace);
    (0..m.vars.len()).map(|i| interp.var(i).unwrap()).collect()
}

fn ibin(op: BinOp, a: i32, b: i32) -> Expr {
    bin(op, int(a), int(b))
}

/// D-arith: int arithmetic wraps, truncates toward zero, and division by zero gives 0.
#[test]
fn d_arith_int_wraps_and_div_by_zero_is_zero() {
    let got = eval_all(
        vec![
            ibin(BinOp::Add, i32::MAX, 1),
            ibin(BinOp::Mul, 1 << 20, 1 << 12),
            ibin(BinOp::Div, -7, 2),
            ibin(BinOp::Div, 5, 0),
            ibin(BinOp::Div, i32::MIN, -1),
            bin(BinOp::Div, num(1.0), num(0.0)),
            ibin(BinOp::Lt, -1, 0),
            bin(BinOp::Eq, widen(int(2)), num(2.0)),
        ],
        0,
    );
    assert_eq!(
        got,
        vec![
            Value::Int(i32::MIN),
            Value::Int(0),
            Value::Int(-3),
            Value::Int(0),
            Value::Int(i32::MIN),
            Value::Num(0.0),
            Value::Bool(true),
            Value::Bool(true),
        ]
    );
}

/// D-builtin: distance and bearing are mathf's, abs(int) wraps, min/max/clamp as specified.
#[test]
fn d_builtin_values() {
    let pos = |x: f32, y: f32| c(Value::Pos(x, y), Type::Pos);
    let pose = c(Value::Pose(0.0, 0.0, 0.0), Type::Pose);
    let got = eval_all(
        vec![
            builtin(
                Builtin::Distance,
                vec![pos(0.0, 0.0), pos(3.0, 4.0)],
                Type::Length,
            ),
            builtin(Builtin::Bearing, vec![pose, pos(0.0, 1.0)], Type::Angle),
            builtin(Builtin::Abs, vec![int(i32::MIN)], Type::Int),
            builtin(Builtin::Min, vec![int(3), int(-2)], Type::Int),
            builtin(Builtin::Max, vec![num(0.5), num(1.5)], Type::Real),
            builtin(
                Builtin::Clamp,
                vec![num(7.0), num(0.0), num(1.0)],
                Type::Real,
            ),
        ],
        0,
    );
    assert_eq!(got[0], Value::Num(mindart_lang::mathf::hypot(3.0, 4.0)));
    assert_eq!(
        got[1],
        Value::Num(mindart_lang::mathf::bearing(0.0, 0.0, 0.0, 0.0, 1.0))
    );
    assert_eq!(
        &got[2..],
        &[
            Value::Int(i32::MIN),
            Value::Int(-2),
            Value::Num(1.5),
            Value::Num(1.0)
        ]
    );
}

/// D-stack: push on a full stack does nothing; pop and top of an empty stack give the zero value.
#[test]
fn d_stack_bounded_push_and_zero_pop() {
    let st = Type::Stack(Box::new(Type::Int), 2);
    let s = Place::Var(0);
    let code = vec![
        Instr::Assign {
            place: Place::Var(1),
            value: Expr {
                kind: ExprKind::Stack(StackMethod::Top, s),
                ty: Type::Int,
            },
        },
        Instr::Push {
            stack: s,
            value: int(1),
        },
        Instr::Push {
            stack: s,
            value: int(2),
        },
        Instr::Push {
            stack: s,
            value: int(3),
        },
        Instr::Assign {
            place: Place::Var(2),
            value: Expr {
                kind: ExprKind::Stack(StackMethod::Full, s),
                ty: Type::Bool,
            },
        },
        Instr::Pop {
            stack: s,
            dest: Some(Place::Var(3)),
        },
        Instr::Pop {
            stack: s,
            dest: None,
        },
        Instr::Pop {
            stack: s,
            dest: Some(Place::Var(4)),
        },
    ];
    let vars = vec![
        var_decl("s", st),
        var_decl("top", Type::Int),
        var_decl("full", Type::Bool),
        var_decl("first", Type::Int),
        var_decl("empty_pop", Type::Int),
    ];
    let mut init = vars.clone();
    init[4].init = Value::Int(99);
    let m = module(
        vec![state("S", vec![behavior("B", 1, Trigger::Always, code)])],
        &[],
        init,
    );
    let mut port = ScriptedPort::new(&m, &Script::default()).unwrap();
    let mut interp = Interp::new(&m);
    interp.tick(&mut port, 0, 100, &mut NoTrace);
    let v: Vec<Value> = (0..5).map(|i| interp.var(i).unwrap()).collect();
    assert_eq!(
        v,
        vec![
            Value::Int(0),
            Value::Int(0),
            Value::Bool(true),
            Value::Int(2),
            Value::Int(0)
        ]
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, failure_persistence: None, ..ProptestConfig::default() })]

    /// D-random: int random stays in [lo, hi) (lo when hi <= lo); real random in [lo, hi].
    #[test]
    fn d_random_in_range(lo in -1000i32..1000, span in -5i32..2000, seed in 0u64..10_000) {
        let hi = lo + span;
        let got = eval_all(
            vec![
                builtin(Builtin::Random, vec![int(lo), int(hi)], Type::Int),
                builtin(Builtin::Random, vec![num(lo as f32), num(hi as f32)], Type::Real),
            ],
            seed,
        );
        let Value::Int(k) = got[0] else { panic!("{:?}", got[0]) };
        if hi <= lo {
            prop_assert_eq!(k, lo);
        } else {
            prop_assert!(lo <= k && k < hi);
        }
        let x = got[1].as_f32();
        prop_assert!((lo.min(hi) as f32) <= x && x <= (lo.max(hi) as f32));
    }
}

/// A script naming a sensor the platform lacks is an error pointing at the name.
#[test]
fn scripted_unknown_sensor_points_at_its_name() {
    let m = module(vec![state("S", vec![])], &[], vec![]);
    let text = "[[sensor]]\nname = \"ir_back\"\nat = 0\nvalue = true\n";
    let e = ScriptedPort::from_toml(&m, text).err().unwrap();
    assert_eq!(e.message, "the platform has no sensor `ir_back`");
    assert_eq!(&text[e.span.unwrap()], "\"ir_back\"");
    let bad_time = "[[sensor]]\nname = \"ir_front\"\nat = \"3 weeks\"\nvalue = true\n";
    let e = ScriptedPort::from_toml(&m, bad_time).err().unwrap();
    assert!(e.message.contains("not a time"), "{}", e.message);
    let bad_value = "[[sensor]]\nname = \"ir_front\"\nat = 0\nvalue = 3\n";
    let e = ScriptedPort::from_toml(&m, bad_value).err().unwrap();
    assert_eq!(&bad_value[e.span.unwrap()], "3");
}
