//! A user's own platform runs in the simulator (D-sim-22): its members bind to the
//! registry's models by name and type — here a range sensor `sonar: real`, a contact sensor
//! `bump: bool` and a differential drive — and a member with no model is an error naming it.

use mindart_lang::pipeline::compile_str;
use mindart_runtime::sim::registry::SENSORS;
use mindart_runtime::sim::{Layout, Scenario, World};
use mindart_runtime::team::{run_team, TeamConfig};
use mindart_runtime::trace::NoTrace;

const MYBOT: &str = r#"
platform MyBot {
    sensor sonar: real
    sensor bump: bool
    actuator drive(left: real, right: real)
}

program Wall on MyBot {
    var nearest: real = 100.0
    var readings: int = 0
    initial state Go {
        behavior Back priority 3 when bump {
            drive(-0.5, -0.5) for 1s
        }
        behavior Turn priority 2 when sonar < 0.4 {
            drive(0.6, -0.6) for 500ms
        }
        behavior Cruise priority 1 always {
            if sonar < nearest {
                nearest = sonar
            }
            readings = readings + 1
            drive(0.8, 0.8) for 200ms
        }
    }
}
"#;

/// Pins D-sim-22: the platform binds, the robot drives, and its sonar reads the distance to
/// what is ahead (within `sonar.range`, so it sees the wall it drives at).
#[test]
fn a_users_platform_with_a_range_sensor_runs_in_the_simulator() {
    let c = compile_str("mybot.mbl", MYBOT, &[]);
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    let m = c.module.expect("lowers");
    let sc = Scenario::default_scenario();
    let cfg = TeamConfig {
        robots: 1,
        layout: Layout::Uniform,
        seed: 3,
        until_ms: 60_000,
        dt_ms: Some(100),
        record_paths: false,
    };
    let run = run_team(&m, &sc, &cfg, &mut NoTrace).unwrap_or_else(|e| panic!("{e}"));
    let r = &run.report.per_robot[0];
    assert!(r.distance_m > 1.0, "the robot drove: {r:?}");
    let nearest = r.vars[0].as_f64().unwrap_or(f64::NAN);
    let readings = r.vars[1].as_i64().unwrap_or(0);
    assert!(readings > 10, "{r:?}");
    assert!(
        (0.0..sc.sonar.range).contains(&nearest),
        "the sonar saw something within its range: {nearest}"
    );
}

/// Pins D-sim-22: a member with no model, or with another type than its model's, is named.
#[test]
fn members_without_a_model_are_named() {
    let src = MYBOT
        .replace(
            "sensor bump: bool",
            "sensor lidar: real\n    sensor sonar_b: bool",
        )
        .replace("when bump", "when lidar < 1.0 or sonar_b");
    let src = src.replace("sensor sonar: real", "sensor sonar: bool");
    let src = src.replace("sonar < 0.4", "sonar").replace(
        "if sonar < nearest {\n                nearest = sonar\n            }",
        "",
    );
    let c = compile_str("mybot.mbl", &src, &[]);
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    let m = c.module.expect("lowers");
    let e = World::bind(&m.platform).expect_err("must not bind");
    let text = e.to_string();
    assert!(
        text.contains("sensor `lidar: real` has no simulator model"),
        "{text}"
    );
    assert!(
        text.contains("sensor `sonar_b: bool` has no simulator model"),
        "{text}"
    );
    assert!(text.contains("sensor `sonar` must be real"), "{text}");
    assert!(
        text.contains("sonar: real"),
        "the known models are listed: {text}"
    );
}

/// Every simulator sensor kind has exactly one registry entry, with a distinct name.
#[test]
fn the_registry_names_each_model_once() {
    let mut names: Vec<&str> = SENSORS.iter().map(|m| m.name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), SENSORS.len());
    for m in SENSORS {
        assert_eq!(m.sensor.name(), m.name);
    }
}
