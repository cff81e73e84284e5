//! Rule F-2 on the simulator: the forager's emitted firmware, driven through a `Hal` backed by
//! the simulated world (`World::port`), gives exactly the interpreter's trace for the same
//! scenario and seed — program events and the world's events alike — for a team of robots.
//! And a different program on the same world does not match, so the comparison can fail.

use firmware_tests::{ex_forager, first_difference, fixtures};
use mindart_lang::ir::Module;
use mindart_runtime::interp::Interp;
use mindart_runtime::sim::{Layout, Scenario, World, WorldEvent};
use mindart_runtime::trace::{TraceEvent, TraceSink, VecTrace};
use std::path::Path;

const DT: u32 = 100;

fn forager() -> Module {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/forager.mbl");
    fixtures::load(&fixtures::Origin::File(p))
        .map(|(m, _)| m)
        .unwrap_or_else(|| panic!("the forager checks clean"))
}

type Run = (Vec<TraceEvent>, Vec<WorldEvent>);

/// The interpreter on the world, robots in index order then one world step per tick (as
/// `team::run_team` does).
fn interp_on_world(module: &Module, robots: usize, layout: Layout, seed: u64, until: u32) -> Run {
    let scenario = Scenario::default_scenario();
    let binding = World::bind(&module.platform).unwrap_or_else(|e| panic!("{e}"));
    let mut world = World::new(&scenario, robots, layout, seed);
    let mut programs: Vec<Interp<'_>> = (0..world.robots()).map(|_| Interp::new(module)).collect();
    let mut trace = VecTrace::new(0);
    let mut world_events = Vec::new();
    let mut now = 0;
    while now < until {
        for (r, p) in programs.iter_mut().enumerate() {
            if !world.is_alive(r, now) {
                continue;
            }
            trace.set_robot(r as u32);
            let mut port = world.port(&binding, r, now);
            p.tick(&mut port, now, DT, &mut trace);
        }
        world.step(now, DT);
        world_events.extend(world.drain_events());
        now += DT;
    }
    (trace.events, world_events)
}

/// The emitted firmware of the forager on the same world, through the generated `Hal`.
fn firmware_on_world(module: &Module, robots: usize, layout: Layout, seed: u64, until: u32) -> Run {
    use ex_forager::adapter::PortHal;
    use ex_forager::program as fw;
    let scenario = Scenario::default_scenario();
    let binding = World::bind(&module.platform).unwrap_or_else(|e| panic!("{e}"));
    let mut world = World::new(&scenario, robots, layout, seed);
    let mut programs: Vec<fw::Program> = (0..world.robots())
        .map(|_| fw::Program::new(fw::Params::default()))
        .collect();
    let mut events = Vec::new();
    let mut world_events = Vec::new();
    let mut now = 0;
    while now < until {
        for (r, p) in programs.iter_mut().enumerate() {
            if !world.is_alive(r, now) {
                continue;
            }
            let mut port = world.port(&binding, r, now);
            let mut hal = PortHal {
                port: &mut port,
                record: true,
                events: std::mem::take(&mut events),
                robot: r as u32,
            };
            p.tick(&mut hal, now);
            events = hal.events;
        }
        world.step(now, DT);
        world_events.extend(world.drain_events());
        now += DT;
    }
    (events, world_events)
}

#[test]
fn f2_forager_firmware_on_the_simulator_matches_the_interpreter() {
    let m = forager();
    for (robots, layout, seed) in [
        (1, Layout::Uniform, 1),
        (2, Layout::Clumped, 7),
        (4, Layout::Uniform, 42),
    ] {
        let until = 400_000;
        let (ia, iw) = interp_on_world(&m, robots, layout, seed, until);
        let (fa, fw) = firmware_on_world(&m, robots, layout, seed, until);
        assert!(
            ia.len() > 100,
            "{robots} robots: the run does something ({} events)",
            ia.len()
        );
        assert!(
            iw.iter().any(|e| matches!(e, WorldEvent::Grab { .. })),
            "{robots} robots, seed {seed}: some target is grabbed in {until} ms"
        );
        if let Some(d) = first_difference(&ia, &fa) {
            panic!("{robots} robots, {layout:?}, seed {seed}: program traces differ at {d}");
        }
        assert_eq!(iw, fw, "{robots} robots, seed {seed}: the worlds diverged");
    }
}

#[test]
fn f2_a_different_program_on_the_simulator_does_not_match() {
    // The forager with no localization behaves differently in the same world: the
    // comparison above can fail.
    let m = forager();
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/forager.mbl");
    let c = mindart_lang::pipeline::compile_path(&p, &["no_localize=true".to_string()])
        .unwrap_or_else(|e| panic!("{e}"));
    let other = c.module.unwrap_or_else(|| panic!("lowered"));
    assert_ne!(other, m);
    let until = 300_000;
    let (ia, _) = interp_on_world(&other, 2, Layout::Clumped, 7, until);
    let (fa, _) = firmware_on_world(&m, 2, Layout::Clumped, 7, until);
    assert!(first_difference(&ia, &fa).is_some());
}
