//! Values from MBL source to the port (rules D-arith, D-builtin, D-random, D-time, D-11) and
//! the D-rules that had no named test (D-1, D-2, D-4, D-8, D-12, D-14, D-16, D-18): each test
//! compiles a small program, runs the interpreter on the scripted port and asserts what the
//! rule says. Also the regressions of issue 10: a folded param and the same expression at run
//! time agree, mixed int/real builtins are real everywhere, huge angles terminate.

use mindart_lang::ir::{ExprKind, Instr, Module, Value};
use mindart_runtime::interp::Interp;
use mindart_runtime::port::{DeviceState, OpStatus, RobotPort};
use mindart_runtime::scripted::{Script, ScriptedPort};
use mindart_runtime::trace::{Event, NoTrace, VecTrace};
use std::sync::mpsc;
use std::time::Duration;

const PLATFORM: &str = r#"
platform P {
    sensor go: bool
    sensor far: real
    actuator drive(left: real, right: real)
    actuator show(k: int)
    actuator point(a: angle)
    device turret stateful restore 300ms
    op aim(a: angle) uses turret takes 300ms
}
"#;

fn compile(program: &str) -> Module {
    let src = format!("{PLATFORM}\n{program}");
    let c = mindart_lang::pipeline::compile_str("t.mbl", &src, &[]);
    let errors: Vec<String> = c
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| format!("{}: {}", d.code, d.message))
        .collect();
    assert!(errors.is_empty(), "the test program must check: {errors:?}");
    match c.module {
        Some(m) => m,
        None => panic!("no module"),
    }
}

/// Runs `m` for ticks `0, 100, ...` below `until` with the script; returns the trace and port.
fn run(m: &Module, script: &str, until: u32) -> (VecTrace, ScriptedPort) {
    let mut port = match ScriptedPort::from_toml(m, script) {
        Ok(p) => p,
        Err(e) => panic!("script: {e:?}"),
    };
    let mut interp = Interp::new(m);
    let mut trace = VecTrace::new(0);
    let mut now = 0;
    while now < until {
        port.set_time(now);
        interp.tick(&mut port, now, 100, &mut trace);
        now += 100;
    }
    (trace, port)
}

fn commands(port: &ScriptedPort, actuator: usize) -> Vec<Vec<Value>> {
    port.commands
        .iter()
        .filter(|c| c.actuator == actuator)
        .map(|c| c.args.clone())
        .collect()
}

fn param(m: &Module, name: &str) -> Value {
    match m.params.iter().find(|p| p.name == name) {
        Some(p) => p.value,
        None => panic!("no param {name}"),
    }
}

// ---- regressions (issue 10) ----

/// D-arith: `1 == 1.0` compares as f32 (the int widens), folded in a param default exactly as
/// at run time; ints compare exactly where f32 would round them together (2^24 + 1 vs 2^24).
#[test]
fn d_arith_folded_param_equals_the_run_time_comparison() {
    let m = compile(
        r#"program T on P {
    param same: bool = 1 == 1.0
    param exact: bool = 16777217 == 16777216
    param less: bool = 16777216 < 16777217
    var n: int = 1
    initial state S {
        behavior B priority 1 always {
            if n == 1.0 { show(1) } else { show(0) }
            if same { show(2) } else { show(3) }
            wait 1s
        }
    }
}"#,
    );
    assert_eq!(param(&m, "same"), Value::Bool(true));
    assert_eq!(param(&m, "exact"), Value::Bool(false));
    assert_eq!(param(&m, "less"), Value::Bool(true));
    let (_, port) = run(&m, "", 100);
    assert_eq!(
        commands(&port, 1),
        vec![vec![Value::Int(1)], vec![Value::Int(2)]]
    );
}

/// D-builtin, T-10: `min`/`clamp` of an int and a real are real (the int widens), so dividing
/// them by 2 is real division: (0.5, 1.5), not the ints' (0, 1).
#[test]
fn d_builtin_mixed_min_and_clamp_are_real() {
    let m = compile(
        r#"program T on P {
    var n: int = 1
    var k: int = 3
    initial state S {
        behavior B priority 1 always {
            drive(min(n, 2.5) / 2, clamp(k, 0.5, 10) / 2)
            wait 1s
        }
    }
}"#,
    );
    let (_, port) = run(&m, "", 100);
    assert_eq!(
        commands(&port, 0),
        vec![vec![Value::Num(0.5), Value::Num(1.5)]]
    );
}

/// D-random: `random(min(n, 2.5), 5)` draws a real (its bounds are real), in the
/// interpreter as in the IR's types: over 40 draws some is not a whole number, all in [1, 5).
#[test]
fn d_random_with_a_mixed_bound_draws_a_real() {
    let m = compile(
        r#"program T on P {
    var n: int = 1
    var r: real = 0.0
    initial state S {
        behavior B priority 1 always {
            r = random(min(n, 2.5), 5)
            drive(r, 0.0)
            wait 100ms
        }
    }
}"#,
    );
    let random_ty = m.states[0].behaviors[0].code.iter().find_map(|i| match i {
        Instr::Assign { value, .. } => Some(value.ty.clone()),
        _ => None,
    });
    assert_eq!(random_ty, Some(mindart_lang::types::Type::Real));
    let (_, port) = run(&m, "seed = 3", 8000);
    let xs: Vec<f32> = commands(&port, 0)
        .iter()
        .map(|a| match a.first() {
            Some(Value::Num(x)) => *x,
            other => panic!("drive's first argument is {other:?}, not a real"),
        })
        .collect();
    assert!(xs.len() >= 20, "{}", xs.len());
    assert!(xs.iter().all(|x| (1.0..5.0).contains(x)), "{xs:?}");
    assert!(xs.iter().any(|x| x.fract() != 0.0), "{xs:?}");
}

/// D-builtin: `bearing` of a heading of 1e30 rad, and of an infinite one, ends (it used to
/// loop forever in `mathf::wrap`) and gives an angle in (-pi, pi] (0 for the infinite one).
#[test]
fn d_builtin_bearing_with_a_huge_heading_terminates() {
    let m = compile(
        r#"program T on P {
    var a: angle = 1000000000rad
    initial state S {
        behavior B priority 1 always {
            let huge: angle = a * 1000000000.0 * 1000000000.0 * 1000.0
            point(bearing((0m, 0m, huge), (1m, 1m)))
            point(bearing((0m, 0m, huge * 1000000000.0 * 1000000000.0 * 1000000000.0 * 1000000000.0), (1m, 1m)))
            wait 1s
        }
    }
}"#,
    );
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let (_, port) = run(&m, "", 100);
        let _ = tx.send(commands(&port, 2));
    });
    let got = match rx.recv_timeout(Duration::from_secs(20)) {
        Ok(g) => g,
        Err(_) => panic!("the tick did not return: bearing of a huge angle does not terminate"),
    };
    let ([Value::Num(x)], [Value::Num(y)]) = (&got[0][..], &got[1][..]) else {
        panic!("{got:?}")
    };
    let (x, y) = (*x, *y);
    assert!(
        x > -std::f32::consts::PI && x <= std::f32::consts::PI,
        "{x}"
    );
    assert_eq!(y, 0.0);
}

// ---- D-rules without a test before ----

/// D-1: before the first tick the initial state is current and every var holds its initial
/// value (folded from params); nothing has happened until `tick` is called.
#[test]
fn d1_before_the_first_tick_vars_hold_their_initial_values() {
    let m = compile(
        r#"program T on P {
    param base: int = 40
    var n: int = base + 2
    var r: real = base
    state Other { behavior O priority 1 always { wait 1s } }
    initial state S { behavior B priority 1 always { n = 0 wait 1s } }
}"#,
    );
    let interp = Interp::new(&m);
    assert_eq!(interp.state(), 1);
    assert_eq!(interp.var(0), Some(Value::Int(42)));
    // D-11 at folding: an int initializer of a real var is stored as a real.
    assert_eq!(interp.var(1), Some(Value::Num(40.0)));
}

/// A port that records the order of sensor reads, over the scripted port.
struct Reads<'a> {
    inner: &'a mut ScriptedPort,
    reads: Vec<usize>,
}

impl RobotPort for Reads<'_> {
    fn read_sensor(&mut self, s: usize) -> Value {
        self.reads.push(s);
        self.inner.read_sensor(s)
    }
    fn command(&mut self, a: usize, args: &[Value]) {
        self.inner.command(a, args)
    }
    fn op_start(&mut self, op: usize, args: &[Value], now: u32, bound: u32) {
        self.inner.op_start(op, args, now, bound)
    }
    fn op_poll(&mut self, op: usize, now: u32) -> OpStatus {
        self.inner.op_poll(op, now)
    }
    fn op_abort(&mut self, op: usize) {
        self.inner.op_abort(op)
    }
    fn save_device(&mut self, d: usize) -> DeviceState {
        self.inner.save_device(d)
    }
    fn restore_device(&mut self, d: usize, s: DeviceState) {
        self.inner.restore_device(d, s)
    }
    fn random_unit(&mut self) -> f32 {
        self.inner.random_unit()
    }
}

/// D-2: every sensor is read once per tick, in sensor order, however often the program
/// names it; a change at the port within a tick is not seen until the next one.
#[test]
fn d2_each_sensor_is_sampled_once_per_tick_in_order() {
    let m = compile(
        r#"program T on P {
    initial state S {
        behavior B priority 1 when go and far > 1.0 and go {
            if far > 2.0 and go { show(1) }
            wait 100ms
        }
    }
}"#,
    );
    let mut scripted = match ScriptedPort::new(&m, &Script::default()) {
        Ok(p) => p,
        Err(e) => panic!("{e:?}"),
    };
    scripted.set_sensor(0, Value::Bool(true));
    scripted.set_sensor(1, Value::Num(3.0));
    let mut port = Reads {
        inner: &mut scripted,
        reads: Vec::new(),
    };
    let mut interp = Interp::new(&m);
    for k in 0..3 {
        interp.tick(&mut port, k * 100, 100, &mut NoTrace);
    }
    assert_eq!(port.reads, vec![0, 1, 0, 1, 0, 1]);
}

/// D-4, D-14: a behavior blocked on a lock is unblocked in the tick after the holder's
/// `Unlock` released it (event `LockRelease`, then `Unblock` with the resource).
#[test]
fn d4_d14_unlock_releases_and_the_waiter_unblocks() {
    let m = compile(
        r#"program T on P {
    initial state S {
        behavior Low priority 1 always {
            lock turret { wait 500ms }
            wait 5s
        }
        behavior High priority 2 when go {
            lock turret { show(7) }
        }
    }
}"#,
    );
    let script = "[[sensor]]\nname = \"go\"\nat = \"200ms\"\nvalue = true\n";
    let (tr, port) = run(&m, script, 1500);
    let ev: Vec<(u32, &Event)> = tr.events.iter().map(|e| (e.t_ms, &e.event)).collect();
    let t_release = ev.iter().find_map(|(t, e)| match e {
        Event::LockRelease {
            b: (0, 0),
            resources,
        } if resources == &[0] => Some(*t),
        _ => None,
    });
    let t_unblock = ev.iter().find_map(|(t, e)| match e {
        Event::Unblock {
            b: (0, 1),
            resource: 0,
        } => Some(*t),
        _ => None,
    });
    let t_block = ev.iter().find_map(|(t, e)| match e {
        Event::Block { b: (0, 1), .. } => Some(*t),
        _ => None,
    });
    assert_eq!(t_block, Some(200));
    let (Some(r), Some(u)) = (t_release, t_unblock) else {
        panic!("{ev:?}")
    };
    assert!(u > r, "unblocked at {u}, released at {r}");
    assert_eq!(commands(&port, 1).first(), Some(&vec![Value::Int(7)]));
}

/// D-8: a behavior that starts again starts at pc 0 with its locals reset to zero values.
#[test]
fn d8_a_start_resets_the_locals() {
    let m = compile(
        r#"program T on P {
    initial state S {
        behavior B priority 1 always {
            let k: int = 0
            show(k)
            k = 5
            show(k)
            wait 100ms
        }
    }
}"#,
    );
    let (tr, port) = run(&m, "", 400);
    let starts = tr
        .events
        .iter()
        .filter(|e| matches!(e.event, Event::Start { .. }))
        .count();
    assert!(starts >= 2, "{starts}");
    let shown: Vec<Value> = commands(&port, 1).into_iter().flatten().collect();
    assert_eq!(
        &shown[..4],
        &[Value::Int(0), Value::Int(5), Value::Int(0), Value::Int(5)]
    );
}

/// D-11: an int passed for a real actuator parameter reaches the port (and the trace) as a
/// real; an int stored in a real var is stored as a real; an int argument of an int
/// parameter stays an int.
#[test]
fn d11_int_widens_where_a_real_is_declared() {
    let m = compile(
        r#"program T on P {
    var r: real = 0.0
    var n: int = 3
    initial state S {
        behavior B priority 1 always {
            r = n
            drive(n, r)
            show(n)
            wait 1s
        }
    }
}"#,
    );
    let (tr, port) = run(&m, "", 100);
    assert_eq!(
        commands(&port, 0),
        vec![vec![Value::Num(3.0), Value::Num(3.0)]]
    );
    assert_eq!(commands(&port, 1), vec![vec![Value::Int(3)]]);
    assert!(tr.events.iter().any(|e| matches!(
        &e.event,
        Event::Command { actuator: 0, args, .. } if args == &[Value::Num(3.0), Value::Num(3.0)]
    )));
}

/// D-12, D-16: a `for` latches its command once and holds it for its duration; `wait d`
/// takes `d` evaluated when the step begins (a later change does not stretch it); `wait
/// until c` re-evaluates `c` every turn.
#[test]
fn d12_d16_for_and_wait_durations() {
    let m = compile(
        r#"program T on P {
    var d: duration = 300ms
    initial state S {
        behavior B priority 1 always {
            drive(1.0, 1.0) for 200ms
            show(1)
            wait d
            show(2)
            wait until go
            show(3)
            wait 10s
        }
        behavior C priority 2 when far > 1.0 {
            d = 10s
        }
    }
}"#,
    );
    // C preempts B's `wait d` at 400ms and sets d = 10s; B resumes at 500ms.
    let script = "[[sensor]]\nname = \"go\"\nat = \"1500ms\"\nvalue = true\n\
        [[sensor]]\nname = \"far\"\nat = \"400ms\"\nvalue = 3.0\n\
        [[sensor]]\nname = \"far\"\nat = \"500ms\"\nvalue = 0.0\n";
    let (_, port) = run(&m, script, 2500);
    let at = |k: i32| {
        port.commands
            .iter()
            .find(|c| c.actuator == 1 && c.args == [Value::Int(k)])
            .map(|c| c.t_ms)
    };
    assert_eq!(commands(&port, 0).len(), 1, "a `for` latches once");
    let (Some(t1), Some(t2), Some(t3)) = (at(1), at(2), at(3)) else {
        panic!("{:?}", port.commands)
    };
    assert_eq!(t1, 200);
    // `d` was 300ms when the wait began at 200ms; C's `d = 10s` at 400ms does not stretch it.
    assert_eq!(t2, 500);
    assert_eq!(t3, 1500);
}

/// D-18: a command stays latched at the port until the next command to that actuator:
/// finishing, being preempted and changing state send nothing.
#[test]
fn d18_commands_stay_latched() {
    let m = compile(
        r#"program T on P {
    initial state S {
        behavior B priority 1 always {
            drive(0.5, 0.5)
            wait 300ms
            goto Q
        }
        behavior H priority 2 when go {
            show(1)
            wait 100ms
        }
    }
    state Q {
        behavior Idle priority 1 always { wait 10s }
    }
}"#,
    );
    let script = "[[sensor]]\nname = \"go\"\nat = \"100ms\"\nvalue = true\n[[sensor]]\nname = \"go\"\nat = \"300ms\"\nvalue = false\n";
    let (tr, port) = run(&m, script, 2000);
    assert!(tr
        .events
        .iter()
        .any(|e| matches!(e.event, Event::StateChange { .. })));
    assert!(tr
        .events
        .iter()
        .any(|e| matches!(e.event, Event::Preempt { .. })));
    assert_eq!(commands(&port, 0).len(), 1);
    assert_eq!(
        port.latched.first(),
        Some(&vec![Value::Num(0.5), Value::Num(0.5)])
    );
}

/// D-time: durations round to whole ms half up; negative and NaN are 0; huge saturate.
#[test]
fn d_time_rounds_half_up_and_saturates() {
    use mindart_lang::sem::secs_to_ms;
    assert_eq!(secs_to_ms(0.0015), 2);
    assert_eq!(secs_to_ms(0.0014), 1);
    assert_eq!(secs_to_ms(-1.0), 0);
    assert_eq!(secs_to_ms(f32::NAN), 0);
    assert_eq!(secs_to_ms(f32::INFINITY), u32::MAX);
    assert_eq!(secs_to_ms(1e30), u32::MAX);
    // The IR's name for it is the same function.
    assert_eq!(mindart_lang::ir::secs_to_ms(2.5), 2500);
}

/// Lowering makes widening explicit: no arithmetic, comparison or numeric builtin in a
/// lowered program has operands of two representations.
#[test]
fn lowering_leaves_no_mixed_operands() {
    let m = compile(
        r#"program T on P {
    var n: int = 2
    var r: real = 0.5
    initial state S {
        behavior B priority 1 always {
            r = n * r + n / 4 - max(n, r) + clamp(n, r, 9) + random(n, 3.0)
            if n < r or n == 2.0 { show(n) }
            wait 1s
        }
    }
}"#,
    );
    fn check(e: &mindart_lang::ir::Expr) {
        match &e.kind {
            ExprKind::Binary(_, a, b) => {
                let num = |t: &mindart_lang::types::Type| t.is_numeric();
                if num(&a.ty) && num(&b.ty) {
                    let int = |t: &mindart_lang::types::Type| *t == mindart_lang::types::Type::Int;
                    assert_eq!(int(&a.ty), int(&b.ty), "{e:?}");
                }
                check(a);
                check(b);
            }
            ExprKind::Builtin(_, args) => {
                if e.ty.is_numeric() {
                    for a in args {
                        assert_eq!(
                            a.ty == mindart_lang::types::Type::Int,
                            e.ty == mindart_lang::types::Type::Int,
                            "{e:?}"
                        );
                    }
                }
                args.iter().for_each(check);
            }
            ExprKind::Tuple(es) => es.iter().for_each(check),
            ExprKind::Field(x, _) | ExprKind::Unary(_, x) | ExprKind::Convert(_, x) => check(x),
            _ => {}
        }
    }
    for ins in &m.states[0].behaviors[0].code {
        match ins {
            Instr::Assign { value, .. } => check(value),
            Instr::Branch { cond, .. } => check(cond),
            _ => {}
        }
    }
}

/// D-17: a straight run longer than the 10 000-instruction guard is still one turn (the
/// behavior's budget is its code length), so a long section holds its locks for the ticks
/// the timing model prices, not one more.
#[test]
fn d17_a_straight_run_longer_than_the_guard_is_one_turn() {
    let steps = "            k = k + 1\n".repeat(12_000);
    let m = compile(&format!(
        r#"program T on P {{
    initial state S {{
        behavior B priority 1 always {{
            let k: int = 0
{steps}            show(k)
            wait 1s
        }}
    }}
}}"#
    ));
    let len = m.states[0].behaviors[0].code.len();
    assert!(len > 12_000, "{len}");
    assert!(mindart_lang::ir::timing::turn_fuel(&m.states[0].behaviors[0]) as usize > len);
    // One tick (t = 0): the whole run and the `show` happen in it.
    let (_, port) = run(&m, "", 100);
    assert_eq!(commands(&port, 1), vec![vec![Value::Int(12_000)]]);
}
