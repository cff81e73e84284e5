//! Scenario files: the default parses, user files lay over it, `--set` overrides, and every
//! bad scenario gets an error that points into the TOML (snapshots of the rendered error).

use mindart_runtime::sim::{Layout, Scenario};

fn err(text: &str) -> String {
    match Scenario::from_toml_str("scenario.toml", text) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn default_scenario_parses_with_the_documented_figures() {
    let s = Scenario::default_scenario();
    assert_eq!(s.targets.count, 9);
    assert_eq!(s.targets.layout, Layout::Uniform);
    assert!((s.arena.width - 8.0).abs() < 1e-12 && (s.arena.height - 8.0).abs() < 1e-12);
    assert!((s.ir.range - 0.7).abs() < 1e-12);
    assert!((s.robots.speed - 0.25).abs() < 1e-12);
    assert!((s.robots.turn_rate - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert!((s.beacon.range - 4.5).abs() < 1e-12);
    assert!((s.landmarks.l1 - 2.0).abs() < 1e-12 && (s.landmarks.l2 - 2.0).abs() < 1e-12);
    assert!((s.home.radius - 1.0).abs() < 1e-12);
    assert_eq!(s.landmarks.colors, [0, 1, 2]);
}

#[test]
fn a_user_file_overrides_only_what_it_gives() {
    let s = Scenario::from_toml_str(
        "lab.toml",
        "[arena]\nwidth = \"12m\"\n[robots]\nspeed = \"30cm/s\"\n[faults]\nsensor_dropout = 0.1\n",
    );
    let s = match s {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    assert!((s.arena.width - 12.0).abs() < 1e-12);
    assert!(
        (s.arena.height - 8.0).abs() < 1e-12,
        "height keeps its default"
    );
    assert!((s.robots.speed - 0.3).abs() < 1e-12);
    assert!((s.faults.sensor_dropout - 0.1).abs() < 1e-12);
    assert_eq!(s.targets.count, 9);
}

/// Pins D-sim-3.
#[test]
fn unknown_key_points_at_it() {
    insta::assert_snapshot!(err("[robots]\nradius = \"0.15m\"\nspeeed = \"0.3m/s\"\n"));
}

/// Pins D-sim-2, D-sim-3.
#[test]
fn bad_unit_points_at_the_value() {
    insta::assert_snapshot!(err(
        "[arena]\nwidth = \"8m\"\n\n[robots]\nspeed =   \"3kph\"\n"
    ));
}

/// Pins D-sim-3.
#[test]
fn wrong_type_points_at_the_value() {
    insta::assert_snapshot!(err("[arena]\nwidth = 8\n"));
}

/// Pins D-sim-2.
#[test]
fn unit_of_another_dimension_is_rejected() {
    insta::assert_snapshot!(err("[ir]\nrange = \"0.7s\"\n"));
}

/// Pins D-sim-3.
#[test]
fn unknown_key_inside_an_inline_table() {
    insta::assert_snapshot!(err(
        "[arena]\nobstacles = [ { center = [\"1m\", \"1m\"], sise = [\"1m\", \"1m\"] } ]\n"
    ));
}

/// Pins D-sim-3.
#[test]
fn toml_syntax_error_has_a_line() {
    insta::assert_snapshot!(err("[robots]\nspeed = \"0.3m/s\n"));
}

/// Pins D-sim-3.
#[test]
fn home_outside_the_arena_is_an_error() {
    insta::assert_snapshot!(err("[home]\nposition = [\"20m\", \"0m\"]\n"));
}

#[test]
fn bad_layout_name() {
    insta::assert_snapshot!(err("[targets]\nlayout = \"scattered\"\n"));
}

#[test]
fn set_overrides_figures_and_aliases() {
    let mut s = Scenario::default_scenario();
    for (k, v) in [
        ("arena.width", "10m"),
        ("robots", "4"),
        ("layout", "clumped"),
        ("robots.speed", "\"0.3m/s\""),
        ("faults.sensor_dropout", "0.05"),
    ] {
        if let Err(e) = s.set(k, v) {
            panic!("{k}={v}: {e}");
        }
    }
    assert!((s.arena.width - 10.0).abs() < 1e-12);
    assert_eq!(s.robots.count, 4);
    assert_eq!(s.targets.layout, Layout::Clumped);
    assert!((s.robots.speed - 0.3).abs() < 1e-12);
    assert!((s.faults.sensor_dropout - 0.05).abs() < 1e-12);
    // Overrides accumulate: the earlier ones are kept.
    assert!((s.arena.width - 10.0).abs() < 1e-12);
}

/// Pins D-sim-3.
#[test]
fn set_errors_name_the_key_and_leave_the_scenario_unchanged() {
    let mut s = Scenario::default_scenario();
    let before = s.clone();
    let e1 = s.set("robots.speed", "3kph").err().map(|e| e.to_string());
    let e2 = s.set("arena.widht", "3m").err().map(|e| e.to_string());
    let e3 = s.set("width", "3m").err().map(|e| e.to_string());
    let e4 = s
        .set("faults.sensor_dropout", "2")
        .err()
        .map(|e| e.to_string());
    assert_eq!(s, before);
    insta::assert_snapshot!(format!("{e1:?}\n{e2:?}\n{e3:?}\n{e4:?}"));
}

#[test]
fn occluders_and_deaths_parse() {
    let s = Scenario::from_toml_str(
        "faults.toml",
        "[faults]\ndeaths = [ { robot = 1, at = \"2min\" } ]\noccluders = [ { center = [\"1m\", \"0m\"], radius = \"0.3m\", from = \"10s\", until = \"20s\" }, { a = [\"1m\", \"1m\"], b = [\"1m\", \"2m\"] } ]\n",
    );
    let s = match s {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(s.faults.deaths.len(), 1);
    assert_eq!(s.faults.deaths[0].at_ms, 120_000);
    assert_eq!(s.faults.occluders.len(), 2);
    assert!(s.faults.occluders[0].active(10_000) && !s.faults.occluders[0].active(20_000));
    assert!(s.faults.occluders[1].active(0) && s.faults.occluders[1].active(u32::MAX - 1));
}

/// D-sim-7, `home.zones`: "landmarks" puts a drop-off disc in front of each landmark (the home
/// disc moved by the landmark's offset from landmark 2); "one" keeps the home disc alone; any
/// other value is a located error naming both.
#[test]
fn dsim7_home_zones_one_or_in_front_of_each_landmark() {
    use mindart_runtime::sim::World;
    let mut sc = Scenario::default_scenario();
    let one = World::new(&sc, 1, Layout::Uniform, 1).drop_off_zones();
    assert_eq!(one, vec![sc.home.position]);
    sc.set("home.zones", "landmarks").unwrap();
    let w = World::new(&sc, 1, Layout::Uniform, 1);
    let zones = w.drop_off_zones();
    let l = w.landmark_positions();
    assert_eq!(zones.len(), 3);
    for (z, lm) in zones.iter().zip(l) {
        let d = (z.0 - lm.0, z.1 - lm.1);
        let home = (sc.home.position.0 - l[1].0, sc.home.position.1 - l[1].1);
        assert!(
            (d.0 - home.0).abs() < 1e-9 && (d.1 - home.1).abs() < 1e-9,
            "{z:?} {lm:?}"
        );
    }
    let e = sc.set("home.zones", "three").unwrap_err().to_string();
    assert!(e.contains("one") && e.contains("landmarks"), "{e}");
}
