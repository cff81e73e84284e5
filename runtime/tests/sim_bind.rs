//! Binding a platform: the MinDART platform binds; a member the simulator does not implement
//! is an error that lists it and the known names.

mod sim_support;

use mindart_lang::ir::OpIr;
use mindart_lang::source::Span;
use mindart_runtime::sim::{SimOp, SimSensor, World};

/// Pins D-sim-22.
#[test]
fn the_mindart_platform_binds_by_name() {
    let b = sim_support::binding();
    assert_eq!(b.sensors[sim_support::HOLDING], SimSensor::Holding);
    assert_eq!(b.ops[sim_support::LOCALIZE], SimOp::Localize);
    assert_eq!(b.ops[sim_support::TURN], SimOp::Turn);
}

/// Pins D-sim-22.
#[test]
fn unknown_members_are_listed_with_the_known_ones() {
    let mut p = sim_support::mindart_platform();
    p.ops.push(OpIr {
        name: "fly".into(),
        params: vec![],
        ret: None,
        devices: vec![],
        actuators: vec![],
        takes_ms: 0,
        atomic: false,
        span: Span::default(),
    });
    p.sensors[0].name = "sonar".into();
    p.actuators[0].params.pop();
    match World::bind(&p) {
        Ok(_) => panic!("must not bind"),
        Err(e) => insta::assert_snapshot!(e.to_string()),
    }
}
