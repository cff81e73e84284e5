//! Faults and hostile inputs degrade a run, never crash it: random commands (including
//! non-finite arguments), ops, scenario overrides and faults keep every robot inside the arena.

mod sim_support;

use mindart_lang::ir::Value;
use mindart_runtime::port::RobotPort;
use mindart_runtime::sim::{Layout, Scenario, World};
use proptest::prelude::*;
use sim_support::*;

fn num() -> impl Strategy<Value = f32> {
    prop_oneof![
        -2.0f32..2.0,
        Just(f32::NAN),
        Just(f32::INFINITY),
        Just(f32::NEG_INFINITY),
        Just(1e30f32),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    /// Pins D-sim-5, D-sim-6, D-sim-11, D-sim-19: robots stay inside the walls whatever runs.
    #[test]
    fn random_commands_and_faults_never_crash(
        robots in 1usize..5,
        seed in 0u64..1000,
        clumped in any::<bool>(),
        dropout in 0.0f64..1.0,
        cmds in proptest::collection::vec((0usize..4, 0usize..10, num(), num()), 1..200),
    ) {
        let b = binding();
        let mut s = Scenario::default_scenario();
        let death = format!("[{{ robot = 0, at = \"{}ms\" }}]", seed * 10);
        let ok = s.set_all(&[
            ("faults.sensor_dropout", &dropout.to_string()),
            ("faults.deaths", &death),
            ("faults.occluders", "[{ center = [\"1m\", \"0.5m\"], radius = \"0.3m\", from = \"2s\", until = \"6s\" }]"),
        ]);
        prop_assert!(ok.is_ok(), "{:?}", ok);
        let layout = if clumped { Layout::Clumped } else { Layout::Uniform };
        let mut w = World::new(&s, robots, layout, seed);
        let mut now = 0;
        for (r, what, x, y) in cmds {
            let r = r % robots;
            let mut p = w.port(&b, r, now);
            match what {
                0..=2 => p.command(DRIVE, &[Value::Num(x), Value::Num(y)]),
                3 => p.command(GRIPPER, &[Value::Bool(x > 0.0)]),
                4 => p.command(BEACON, &[Value::Bool(y > 0.0)]),
                5 => { p.op_start(TURN, &[Value::Num(x)], now, 3000); }
                6 => { p.op_start(AIM_TURRET, &[Value::Num(x)], now, 300); }
                7 => { p.op_start(LOCALIZE, &[], now, 0); let _ = p.op_poll(LOCALIZE, now); }
                8 => { p.op_start(SIGHT_LANDMARK, &[Value::Num(x)], now, 400); }
                _ => { let _ = p.read_sensor((x.abs() as usize) % 9); }
            }
            for k in 0..robots {
                let mut p = w.port(&b, k, now);
                let _ = p.op_poll(TURN, now);
                let _ = p.op_poll(AIM_TURRET, now);
                let _ = p.op_poll(SIGHT_LANDMARK, now);
            }
            w.step(now, 100);
            now += 100;
        }
        let bounds = w.scenario().arena.bounds();
        for k in 0..robots {
            let (x, y, th) = w.robot_pose(k);
            prop_assert!(x.is_finite() && y.is_finite() && th.is_finite());
            prop_assert!(bounds.contains((x, y)), "robot {} at ({}, {})", k, x, y);
        }
    }

    /// Pins D-sim-3: no scenario text panics the loader.
    #[test]
    fn any_scenario_text_is_an_answer_not_a_panic(text in "[\\[\\]a-z_.= \"0-9\n,{}-]{0,120}") {
        let _ = Scenario::from_toml_str("fuzz.toml", &text);
    }

    /// Pins D-sim-3: no override panics, and a failed one changes nothing.
    #[test]
    fn any_override_is_an_answer_not_a_panic(key in "[a-z_.]{0,20}", value in "[\\[\\]a-z0-9\". ,/-]{0,20}") {
        let mut s = Scenario::default_scenario();
        let before = s.clone();
        if s.set(&key, &value).is_err() {
            prop_assert_eq!(s, before);
        }
    }
}
