//! Golden traces of small hand-built programs, one per dynamic-semantics rule (docs/spec.md).
//! Each snapshot is the JSONL trace the emitted firmware must reproduce; each test also asserts
//! the rule's point directly.

mod interp_support;

use interp_support::*;
use mindart_lang::ir::*;
use mindart_lang::syntax::ast::Protocol;
use mindart_lang::types::Type;
use mindart_runtime::interp::Interp;
use mindart_runtime::scripted::{run_scripted, Script, ScriptedPort};
use mindart_runtime::trace::{Event, VecTrace};

fn events(tr: &VecTrace) -> Vec<(u32, Event)> {
    tr.events
        .iter()
        .map(|e| (e.t_ms, e.event.clone()))
        .collect()
}

fn at(tr: &VecTrace, pred: impl Fn(&Event) -> bool) -> Vec<u32> {
    tr.events
        .iter()
        .filter(|e| pred(&e.event))
        .map(|e| e.t_ms)
        .collect()
}

/// D-7, D-9, D-12: a higher-priority behavior preempts a `for`; on resume the command is latched
/// again for the time that remains.
#[test]
fn d7_d9_preempt_and_resume_relatches_for() {
    let m = module(
        vec![state(
            "S",
            vec![
                behavior(
                    "Cruise",
                    1,
                    Trigger::Always,
                    vec![drive_for(0.5, 0.5, 2000)],
                ),
                behavior(
                    "Avoid",
                    2,
                    when(sensor(BUMP_FRONT)),
                    vec![drive_for(-1.0, -1.0, 500)],
                ),
            ],
        )],
        &[],
        vec![],
    );
    let tr = run(
        &m,
        r#"
        [[sensor]]
        name = "bump_front"
        at = "500ms"
        value = true
        [[sensor]]
        name = "bump_front"
        at = "700ms"
        value = false
        "#,
        2500,
    );
    assert_eq!(
        at(&tr, |e| matches!(
            e,
            Event::Preempt {
                b: (0, 0),
                by: (0, 1)
            }
        )),
        vec![500]
    );
    assert_eq!(
        at(&tr, |e| matches!(e, Event::Resume { b: (0, 0) })),
        vec![1100]
    );
    // re-latched at resume, and Cruise's 2 s end on the wall clock at 2000
    assert!(events(&tr).contains(&(
        1100,
        Event::Command {
            b: (0, 0),
            actuator: DRIVE,
            args: vec![Value::Num(0.5), Value::Num(0.5)]
        }
    )));
    assert_eq!(
        at(&tr, |e| matches!(e, Event::Finish { b: (0, 0) })).first(),
        Some(&2000)
    );
    insta::assert_snapshot!(tr.to_jsonl());
}

/// D-10, D-time: timers are wall clock: a `wait 1s` preempted for 2 s ends at resume.
#[test]
fn d10_wall_clock_wait_ends_at_resume() {
    let m = module(
        vec![state(
            "S",
            vec![
                behavior(
                    "Slow",
                    1,
                    Trigger::Always,
                    vec![wait(1000), drive(1.0, 1.0), wait(100000)],
                ),
                behavior("Busy", 2, when(sensor(BUMP_FRONT)), vec![wait(2000)]),
            ],
        )],
        &[],
        vec![],
    );
    let tr = run(
        &m,
        r#"
        [[sensor]]
        name = "bump_front"
        at = 200
        value = true
        [[sensor]]
        name = "bump_front"
        at = 300
        value = false
        "#,
        3000,
    );
    // Busy runs 200..2200 (finishes at 2200); Slow resumes at 2300 and its wait is long over.
    assert_eq!(
        at(&tr, |e| matches!(e, Event::Finish { b: (0, 1) })),
        vec![2200]
    );
    assert_eq!(
        at(&tr, |e| matches!(e, Event::Resume { b: (0, 0) })),
        vec![2300]
    );
    assert_eq!(
        at(&tr, |e| matches!(e, Event::Command { b: (0, 0), .. })),
        vec![2300]
    );
    insta::assert_snapshot!(tr.to_jsonl());
}

/// The E0301 shape: L and H lock camera, M does not; M runs `mid_ms` while L holds the camera.
fn inversion(protocol: Protocol, mid_ms: u32) -> Module {
    module(
        vec![state(
            "S",
            vec![
                behavior(
                    "L",
                    1,
                    Trigger::Always,
                    vec![lock(&[CAMERA]), wait(2000), unlock(&[CAMERA])],
                ),
                behavior(
                    "M",
                    2,
                    when(sensor(BUMP_FRONT)),
                    vec![drive_for(0.3, 0.3, mid_ms)],
                ),
                behavior(
                    "H",
                    3,
                    when(sensor(IR_FRONT)),
                    vec![lock(&[CAMERA]), drive(0.0, 0.0), unlock(&[CAMERA])],
                ),
            ],
        )],
        &[protocol],
        vec![],
    )
}

const INVERSION_SCRIPT: &str = r#"
[[sensor]]
name = "ir_front"
at = 500
value = true
[[sensor]]
name = "bump_front"
at = 600
value = true
[[sensor]]
name = "bump_front"
at = 700
value = false
[[sensor]]
name = "ir_front"
at = 2500
value = false
"#;

fn h_max_blocking(m: &Module) -> u64 {
    let script = Script::parse(INVERSION_SCRIPT).unwrap();
    let (interp, _, _) = run_scripted(m, &script, 8000, 100, 0).unwrap();
    interp.stats()[2].max_blocking_ms
}

/// D-13, D-20 under `none`: H blocks on L's lock and M, which does not lock, runs ahead of L.
#[test]
fn d13_blocking_under_none_lets_the_middle_run() {
    let m = inversion(Protocol::None, 3000);
    let tr = run(&m, INVERSION_SCRIPT, 5000);
    assert_eq!(
        at(&tr, |e| matches!(
            e,
            Event::Block {
                b: (0, 2),
                resource: CAMERA
            }
        )),
        vec![500]
    );
    // M starts while H is blocked; L only gets the robot back after M is done
    assert_eq!(
        at(&tr, |e| matches!(e, Event::Start { b: (0, 1) })),
        vec![600]
    );
    assert_eq!(
        at(&tr, |e| matches!(e, Event::LockRelease { b: (0, 0), .. })),
        vec![3700]
    );
    assert_eq!(
        at(&tr, |e| matches!(e, Event::Unblock { b: (0, 2), .. })),
        vec![3800]
    );
    insta::assert_snapshot!(tr.to_jsonl());
}

/// D-20 and E0301: under `none`, H's blocking grows with the middle behavior's run time; under
/// `inherit` and `ceiling` it does not.
#[test]
fn d20_e0301_blocking_grows_with_the_middle_only_under_none() {
    let none: Vec<u64> = [1000, 3000, 5000]
        .iter()
        .map(|&d| h_max_blocking(&inversion(Protocol::None, d)))
        .collect();
    assert!(none[0] < none[1] && none[1] < none[2], "{none:?}");
    for p in [Protocol::Inherit, Protocol::Ceiling] {
        let b: Vec<u64> = [1000, 3000, 5000]
            .iter()
            .map(|&d| h_max_blocking(&inversion(p, d)))
            .collect();
        assert!(b.iter().all(|&x| x == b[0]), "{p:?}: {b:?}");
        // within L's 2 s section (20 ticks; it had 1.5 s left), exactly: D-20 counts whole
        // ticks and so does B(H) (rule H-time), no allowance
        assert!(b[0] <= 2000, "{p:?}: {b:?}");
    }
}

/// D-5 `inherit`: the holder runs at the blocked behavior's priority, so M cannot preempt it.
#[test]
fn d5_inherit_raises_the_holder() {
    let m = inversion(Protocol::Inherit, 3000);
    let tr = run(&m, INVERSION_SCRIPT, 5000);
    assert_eq!(
        at(&tr, |e| matches!(e, Event::Block { b: (0, 2), .. })),
        vec![500]
    );
    // L releases when its wait ends (2000), before M ever starts
    assert_eq!(
        at(&tr, |e| matches!(e, Event::LockRelease { b: (0, 0), .. })).first(),
        Some(&2000)
    );
    assert!(at(&tr, |e| matches!(e, Event::Start { b: (0, 1) }))
        .iter()
        .all(|&t| t > 2000));
    insta::assert_snapshot!(tr.to_jsonl());
}

/// D-5/D-6 `ceiling`: holding the camera, L runs at ceiling(camera) = 3 and wins the tie with H
/// by holding a lock, so H never blocks; it starts after L's section.
#[test]
fn d6_ceiling_holder_wins_the_tie() {
    let m = inversion(Protocol::Ceiling, 3000);
    let tr = run(&m, INVERSION_SCRIPT, 5000);
    assert!(at(&tr, |e| matches!(e, Event::Block { .. })).is_empty());
    assert_eq!(
        at(&tr, |e| matches!(e, Event::LockRelease { b: (0, 0), .. })).first(),
        Some(&2000)
    );
    // (ir_front stays on to 2500, so H starts again each tick until then)
    assert_eq!(
        at(&tr, |e| matches!(e, Event::Start { b: (0, 2) })).first(),
        Some(&2100)
    );
    insta::assert_snapshot!(tr.to_jsonl());
}

/// D-6, D-15: an atomic op keeps its behavior the winner until it ends; a non-atomic op is
/// aborted on preemption and started again on resume.
#[test]
fn d6_atomic_op_keeps_the_winner_d15_other_ops_restart() {
    let program = |op| {
        module(
            vec![state(
                "S",
                vec![
                    behavior(
                        "Scan",
                        1,
                        Trigger::Always,
                        vec![call(op, vec![num(0.5)]), drive(1.0, 1.0), wait(100000)],
                    ),
                    behavior("Detect", 2, when(sensor(IR_FRONT)), vec![drive(0.0, 0.0)]),
                ],
            )],
            &[],
            vec![],
        )
    };
    let script = r#"
        [[sensor]]
        name = "ir_front"
        at = 1000
        value = true
        [[sensor]]
        name = "ir_front"
        at = 1100
        value = false
    "#;
    let atomic = run(&program(LOCALIZE), script, 6000);
    // Detect is ready at 1000 but the 5 s scan ends at 5000; Scan runs on to its wait, then
    // Detect would start at 5100 — but its trigger went away at 1100 (D-3: not latched).
    assert!(at(&atomic, |e| matches!(e, Event::Preempt { .. })).is_empty());
    assert_eq!(
        at(&atomic, |e| matches!(e, Event::Unready { b: (0, 1) })),
        vec![1100]
    );
    assert_eq!(
        at(&atomic, |e| matches!(e, Event::OpEnd { b: (0, 0), .. })),
        vec![5000]
    );
    insta::assert_snapshot!("d6_atomic", atomic.to_jsonl());

    let plain = run(&program(TURN), script, 6000);
    assert_eq!(
        at(&plain, |e| matches!(
            e,
            Event::OpAbort {
                b: (0, 0),
                op: TURN
            }
        )),
        vec![1000]
    );
    assert_eq!(
        at(&plain, |e| matches!(
            e,
            Event::OpStart {
                b: (0, 0),
                op: TURN
            }
        )),
        vec![0, 1100]
    );
    assert_eq!(
        at(&plain, |e| matches!(
            e,
            Event::OpEnd {
                b: (0, 0),
                op: TURN
            }
        )),
        vec![4100]
    );
    insta::assert_snapshot!("d15_restart", plain.to_jsonl());
}

/// D-19: `goto` ends the tick with a state change that stops the old state's behaviors and
/// releases their locks; the new state's behaviors start idle and can take them.
#[test]
fn d19_goto_releases_locks() {
    let m = module(
        vec![
            state(
                "A",
                vec![
                    behavior(
                        "Hold",
                        1,
                        Trigger::Always,
                        vec![
                            lock(&[CAMERA]),
                            call(FIND_BEACON, vec![]),
                            wait(5000),
                            unlock(&[CAMERA]),
                        ],
                    ),
                    behavior(
                        "Leave",
                        2,
                        when(sensor(IR_FRONT)),
                        vec![Instr::Goto { state: 1 }],
                    ),
                ],
            ),
            state(
                "B",
                vec![behavior(
                    "Use",
                    1,
                    Trigger::Always,
                    vec![lock(&[CAMERA]), drive(0.1, 0.1), unlock(&[CAMERA])],
                )],
            ),
        ],
        &[],
        vec![],
    );
    let tr = run(
        &m,
        r#"
        [[sensor]]
        name = "ir_front"
        at = 200
        value = true
        "#,
        600,
    );
    let ev = events(&tr);
    let i_change = ev
        .iter()
        .position(|e| e == &(200, Event::StateChange { from: 0, to: 1 }))
        .unwrap();
    assert_eq!(
        ev[i_change + 1],
        (
            200,
            Event::LockRelease {
                b: (0, 0),
                resources: vec![CAMERA]
            }
        )
    );
    assert_eq!(ev[i_change + 2], (200, Event::Stop { b: (0, 0) }));
    assert!(ev.contains(&(
        300,
        Event::LockTake {
            b: (1, 0),
            resources: vec![CAMERA]
        }
    )));
    insta::assert_snapshot!(tr.to_jsonl());
}

/// D-7, D-9: a behavior that `preserves turret` gets its angle back on resume (then waits the
/// turret's 300 ms restore time); without `preserves` it resumes with the turret moved (E0303).
#[test]
fn d9_preserves_restores_the_turret() {
    let program = |preserve: bool| {
        let mut low = behavior(
            "Look",
            1,
            Trigger::Always,
            vec![
                call(AIM_TURRET, vec![num(0.5)]),
                wait(1000),
                call(FIND_BEACON, vec![]),
                wait(100000),
            ],
        );
        if preserve {
            low.preserves = vec![TURRET];
        }
        let high = behavior(
            "Glance",
            2,
            when(sensor(BUMP_FRONT)),
            vec![call(AIM_TURRET, vec![num(-1.0)])],
        );
        module(vec![state("S", vec![low, high])], &[], vec![])
    };
    let script = Script::parse(
        r#"
        [[op]]
        name = "aim_turret"
        sets = "turret"
        [[sensor]]
        name = "bump_front"
        at = 1000
        value = true
        [[sensor]]
        name = "bump_front"
        at = 1100
        value = false
        "#,
    )
    .unwrap();
    for preserve in [true, false] {
        let m = program(preserve);
        let mut port = ScriptedPort::new(&m, &script).unwrap();
        let mut interp = Interp::new(&m);
        let mut tr = VecTrace::new(0);
        let mut at_resume = None;
        for now in (0..3000).step_by(100) {
            port.set_time(now);
            let n = tr.events.len();
            interp.tick(&mut port, now, 100, &mut tr);
            if tr.events[n..]
                .iter()
                .any(|e| matches!(e.event, Event::Resume { b: (0, 0) }))
            {
                at_resume = Some((now, port.device(TURRET).0));
            }
        }
        if preserve {
            // Glance aims at 1000, done at 1300; Look resumes at 1400 with the turret put back
            assert_eq!(at_resume, Some((1400, 0.5)));
            // Look's wait ended at 1300 (wall clock), but the restore step holds it to 1700
            assert_eq!(
                at(&tr, |e| matches!(
                    e,
                    Event::OpStart {
                        b: (0, 0),
                        op: FIND_BEACON
                    }
                )),
                vec![1700]
            );
            insta::assert_snapshot!("d9_preserves", tr.to_jsonl());
        } else {
            assert_eq!(at_resume, Some((1400, -1.0)));
            assert_eq!(
                at(&tr, |e| matches!(
                    e,
                    Event::OpStart {
                        b: (0, 0),
                        op: FIND_BEACON
                    }
                )),
                vec![1400]
            );
        }
    }
}

/// D-3 `every`: ready at most once per period, measured from the last start; the first start is
/// at state entry; `every .. when E` also needs E.
#[test]
fn d3_every_period() {
    let m = module(
        vec![state(
            "S",
            vec![
                behavior(
                    "Tick",
                    1,
                    Trigger::Every {
                        period: ms(1000),
                        when: None,
                    },
                    vec![drive(0.0, 0.0)],
                ),
                behavior(
                    "Seen",
                    2,
                    Trigger::Every {
                        period: ms(1000),
                        when: Some(sensor(IR_LEFT)),
                    },
                    vec![drive(1.0, 0.0)],
                ),
            ],
        )],
        &[],
        vec![],
    );
    let tr = run(
        &m,
        r#"
        [[sensor]]
        name = "ir_left"
        at = 1500
        value = true
        [[sensor]]
        name = "ir_left"
        at = 1800
        value = false
        "#,
        3500,
    );
    assert_eq!(
        at(&tr, |e| matches!(e, Event::Start { b: (0, 0) })),
        vec![0, 1000, 2000, 3000]
    );
    // Seen: its first start waits for ir_left (1500); then no second start (ir_left gone)
    assert_eq!(
        at(&tr, |e| matches!(e, Event::Start { b: (0, 1) })),
        vec![1500]
    );
    insta::assert_snapshot!(tr.to_jsonl());
}

/// D-17: each iteration of `repeat` and `loop` takes at least one tick (the back-edge yields).
#[test]
fn d17_repeat_and_loop_yield_each_iteration() {
    // repeat 3 { drive(1, 1) } lowered with a counter local; then loop { gripper(true) }
    let i = || local(0, Type::Int);
    let code = vec![
        Instr::Assign {
            place: Place::Local(0),
            value: int(0),
        },
        Instr::Branch {
            cond: bin(BinOp::Lt, i(), int(3)),
            then: 2,
            els: 5,
        },
        drive(1.0, 1.0),
        Instr::Assign {
            place: Place::Local(0),
            value: bin(BinOp::Add, i(), int(1)),
        },
        Instr::Yield { target: 1 },
        Instr::Command {
            actuator: GRIPPER,
            args: vec![t()],
        },
        Instr::Yield { target: 5 },
    ];
    let mut b = behavior("Count", 1, Trigger::Always, code);
    b.locals = vec![LocalIr {
        name: "i".into(),
        ty: Type::Int,
    }];
    let m = module(vec![state("S", vec![b])], &[], vec![]);
    let tr = run(&m, "", 600);
    assert_eq!(
        at(&tr, |e| matches!(
            e,
            Event::Command {
                actuator: DRIVE,
                ..
            }
        )),
        vec![0, 100, 200]
    );
    assert_eq!(
        at(&tr, |e| matches!(
            e,
            Event::Command {
                actuator: GRIPPER,
                ..
            }
        )),
        vec![300, 400, 500]
    );
    insta::assert_snapshot!(tr.to_jsonl());
}

/// D-13: two behaviors taking camera and turret in opposite orders under `none` deadlock; the
/// interpreter reports the cycle (what E0304 rules out statically).
#[test]
fn d13_opposite_lock_orders_deadlock() {
    let m = module(
        vec![state(
            "S",
            vec![
                behavior(
                    "A",
                    1,
                    Trigger::Always,
                    vec![
                        lock(&[CAMERA]),
                        wait(1000),
                        lock(&[TURRET]),
                        unlock(&[TURRET]),
                        unlock(&[CAMERA]),
                    ],
                ),
                behavior(
                    "B",
                    2,
                    when(sensor(IR_FRONT)),
                    vec![
                        lock(&[TURRET]),
                        wait(1000),
                        lock(&[CAMERA]),
                        unlock(&[CAMERA]),
                        unlock(&[TURRET]),
                    ],
                ),
            ],
        )],
        &[],
        vec![],
    );
    let script =
        Script::parse("[[sensor]]\nname = \"ir_front\"\nat = 500\nvalue = true\n").unwrap();
    let (interp, _, tr) = run_scripted(&m, &script, 3000, 100, 0).unwrap();
    assert_eq!(interp.deadlocks(), 1);
    assert_eq!(
        at(&tr, |e| matches!(e, Event::Deadlock { b: (0, 0) })),
        vec![1600]
    );
    // nobody runs afterwards: no event after the deadlock
    assert_eq!(tr.events.last().map(|e| e.t_ms), Some(1600));
    insta::assert_snapshot!(tr.to_jsonl());
}

/// Determinism: the same module and script give the same trace, `random` included.
#[test]
fn d21_same_inputs_same_trace() {
    let r = builtin(
        mindart_lang::check::Builtin::Random,
        vec![num(-1.0), num(1.0)],
        Type::Real,
    );
    let m = module(
        vec![state(
            "S",
            vec![
                behavior(
                    "Wander",
                    1,
                    Trigger::Always,
                    vec![Instr::CommandFor {
                        actuator: DRIVE,
                        args: vec![r.clone(), r],
                        duration: ms(300),
                    }],
                ),
                behavior(
                    "Avoid",
                    2,
                    when(sensor(BUMP_FRONT)),
                    vec![drive_for(-1.0, -1.0, 500)],
                ),
            ],
        )],
        &[],
        vec![],
    );
    let script = "seed = 42\n[[sensor]]\nname = \"bump_front\"\nat = 1000\nvalue = true\n[[sensor]]\nname = \"bump_front\"\nat = 1200\nvalue = false\n";
    let a = run(&m, script, 5000).to_jsonl();
    let b = run(&m, script, 5000).to_jsonl();
    assert_eq!(a, b);
    let c = run(&m, &script.replace("42", "43"), 5000).to_jsonl();
    assert_ne!(a, c, "the seed drives `random`");
}

/// `examples/stuck_op.mbl`, lowered: Avoid (priority 5, `when bump_front`) and Fix (priority 1,
/// an atomic `localize` under `lock camera, turret`).
fn stuck_op() -> Module {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/stuck_op.mbl"
    ))
    .expect("example");
    compile("stuck_op.mbl", &src).expect("checks")
}

/// D-takes: `examples/stuck_op.mbl` on `examples/stuck_op.toml`, a port whose atomic
/// `localize` (takes 5 s = 50 ticks) never completes and a bump from 2 s (Avoid is ready
/// from then on, while Fix is inside its atomic `localize`). The interpreter aborts it
/// exactly at its bound (5 s after its start, the port sees `op_abort`), records `OpFault` and no `OpEnd`, the program sees the failure
/// value `none` (it takes the `else` arm: `drive(0, 0)`), and Avoid, ready at 2 s, starts
/// within the blocking bound the analysis proves (5 s), instead of never.
#[test]
fn d_takes_a_stuck_atomic_op_is_cut_off_at_its_bound() {
    let m = stuck_op();
    let (avoid, fix) = (0usize, 1usize);
    let a = mindart_lang::analysis::analyze(&m);
    let facts = a.behavior(0, avoid).expect("facts");
    assert_eq!(facts.start_blocking, Bound::Ms(5_000));
    assert_eq!(facts.blocking, Bound::Ms(5_000));
    let op = m.platform.ops.iter().position(|o| o.name == "localize");
    assert_eq!(op, Some(LOCALIZE));
    assert_eq!(m.platform.ops[LOCALIZE].takes_ms, 5_000);

    let script = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/stuck_op.toml"
    ))
    .expect("script file");
    let script = Script::parse(&script).expect("script");
    let (interp, port, tr) =
        mindart_runtime::scripted::run_scripted_at_tick(&m, &script, 12_000, 0).expect("binds");
    let b = (0, fix);
    assert_eq!(
        at(&tr, |e| *e == Event::OpStart { b, op: LOCALIZE }),
        vec![0]
    );
    assert_eq!(
        at(&tr, |e| *e == Event::OpFault { b, op: LOCALIZE }),
        vec![5_000]
    );
    assert!(at(&tr, |e| matches!(e, Event::OpEnd { .. })).is_empty());
    assert_eq!(port.op_aborts, 1);
    // The failure value is `none`: Fix stops the tracks (the `else` arm) in the fault's turn.
    let stop = Event::Command {
        b,
        actuator: DRIVE,
        args: vec![Value::Num(0.0), Value::Num(0.0)],
    };
    assert_eq!(at(&tr, |e| *e == stop), vec![5_000]);
    assert_eq!(at(&tr, |e| *e == Event::Finish { b }), vec![5_000]);
    // Avoid: ready at 2 s, started once Fix's cut-off op lets go, within the proven bound.
    let av = (0, avoid);
    assert_eq!(
        at(&tr, |e| *e == Event::Ready { b: av }).first(),
        Some(&2_000)
    );
    let started = at(&tr, |e| *e == Event::Start { b: av });
    assert!(started.first().is_some_and(|&t| t <= 7_000), "{started:?}");
    let s = &interp.stats()[avoid];
    assert!(
        s.starts >= 1 && s.max_ready_to_start_ms <= 5_000 && s.max_blocking_ms <= 5_000,
        "{s:?}"
    );
}

/// D-takes for a non-atomic op and for `takes = 0`: a stuck `find_beacon` (400 ms = 4 ticks)
/// is cut off 4 ticks after its start and gives `none`; with `takes = 0` (0 ticks in H-time)
/// the poll in its start turn cuts it off, and the behavior goes on in that same turn.
#[test]
fn d_takes_a_stuck_non_atomic_op_and_a_zero_bound() {
    let src = r#"import "mindart"
program P on MinDART {
    initial state S {
        behavior Look priority 1 every 60s {
            let b: option<angle> = find_beacon()
            if let a = b {
                drive(1, 1)
            } else {
                drive(0, 0)
            }
        }
    }
}
"#;
    let script = Script::parse(
        "seed = 1\n[[op]]\nname = \"find_beacon\"\nstuck = true\nresults = [\"0.3rad\"]\n",
    )
    .expect("script");
    let stop = Event::Command {
        b: (0, 0),
        actuator: DRIVE,
        args: vec![Value::Num(0.0), Value::Num(0.0)],
    };
    let b = (0, 0);
    for (takes, due) in [(400, 400), (0, 0), (450, 500)] {
        let mut m = compile("look.mbl", src).expect("checks");
        m.platform.ops[FIND_BEACON].takes_ms = takes;
        let (_, port, tr) =
            mindart_runtime::scripted::run_scripted_at_tick(&m, &script, 2_000, 0).expect("binds");
        assert_eq!(
            at(&tr, |e| *e == Event::OpStart { b, op: FIND_BEACON }),
            vec![0]
        );
        assert_eq!(
            at(&tr, |e| *e == Event::OpFault { b, op: FIND_BEACON }),
            vec![due],
            "takes {takes}"
        );
        assert_eq!(at(&tr, |e| *e == stop), vec![due], "takes {takes}");
        assert_eq!(port.op_aborts, 1);
    }
}

/// D-sensor-fault: `bump_front` fails from 1 s to 3 s (then reads true). Each tick of the
/// failure records `SensorFault` and reads the zero (`false`), so Avoid is not triggered by
/// a bump that cannot be read; from 3 s it reads true and Avoid becomes ready at once.
#[test]
fn d_sensor_fault_reads_zero_and_is_recorded() {
    let m = stuck_op();
    let script = Script::parse(SENSOR_FAULT_SCRIPT).expect("script");
    let (_, _, tr) =
        mindart_runtime::scripted::run_scripted_at_tick(&m, &script, 4_000, 0).expect("binds");
    let faults = at(&tr, |e| *e == Event::SensorFault { sensor: BUMP_FRONT });
    assert_eq!(faults, (10..30).map(|k| k * 100).collect::<Vec<u32>>());
    assert_eq!(at(&tr, |e| matches!(e, Event::SensorFault { .. })), faults);
    assert_eq!(at(&tr, |e| *e == Event::Ready { b: (0, 0) }), vec![3_000]);
}

/// A script whose `bump_front` fails from 1 s and reads true from 3 s (D-sensor-fault).
pub const SENSOR_FAULT_SCRIPT: &str = "seed = 1\n[[sensor]]\nname = \"bump_front\"\nat = \"1s\"\nvalue = \"fail\"\n[[sensor]]\nname = \"bump_front\"\nat = \"3s\"\nvalue = true\n";
