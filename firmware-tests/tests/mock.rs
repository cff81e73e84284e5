//! Rule F-8: the mock board `mindartc build` writes beside the program (`src/mock.rs`), used
//! as a robot builder would in a host test: `examples/stuck_op.mbl` with a `localize` that
//! never ends, then one that fails, and a bump at 2 s. The kernel cuts the first off at its
//! 5 s bound (D-takes) and faults the second when it reports failure (D-op-fault); Avoid
//! starts within the 5 s `check` proved, and the calls the mock recorded say what happened.

use firmware_tests::ex_stuck_op::mock::{Call, MockError, MockHal, Outcome};
use firmware_tests::ex_stuck_op::program::{Behavior, Command, Event, Op, Params, Program};

fn run(outcome: Outcome<Option<firmware_tests::ex_stuck_op::program::Pose>>) -> MockHal {
    let mut program = Program::new(Params::default());
    let mut hal = MockHal {
        localize: firmware_tests::ex_stuck_op::mock::MockOp {
            outcome,
            started_ms: None,
            last_args: None,
        },
        ..MockHal::default()
    };
    hal.run(&mut program, 9_000, 100, &mut |hal, now| {
        hal.bump_front = Ok((2_000..8_000).contains(&now));
    });
    hal
}

fn started(hal: &MockHal, b: Behavior) -> Vec<u32> {
    hal.events
        .iter()
        .filter(|(_, e)| *e == Event::Start { b: b.at() })
        .map(|&(t, _)| t)
        .collect()
}

/// When `localize` faulted, ms.
fn localize_faults(hal: &MockHal) -> Vec<u32> {
    hal.events
        .iter()
        .filter(|(_, e)| {
            matches!(
                e,
                Event::OpFault {
                    op: Op::Localize,
                    ..
                }
            )
        })
        .map(|&(t, _)| t)
        .collect()
}

#[test]
fn f8_a_hung_op_is_cut_off_at_its_bound_on_the_mock() {
    let hal = run(Outcome::Never);
    let faults = localize_faults(&hal);
    assert_eq!(faults, vec![5_000]);
    assert_eq!(
        hal.calls
            .iter()
            .filter(|c| **c == Call::OpAbort(Op::Localize))
            .count(),
        1
    );
    // The failure value `none` takes the `else` arm: stop.
    assert!(hal.commands().contains(&Command::Drive {
        left: 0.0,
        right: 0.0
    }));
    let avoid = started(&hal, Behavior::WorkAvoid);
    assert!(
        avoid.first().is_some_and(|&t| t <= 2_000 + 5_000),
        "{avoid:?}"
    );
}

#[test]
fn f8_a_failed_op_faults_without_an_abort_on_the_mock() {
    let hal = run(Outcome::After {
        ms: 1_000,
        result: Err(MockError),
    });
    let faults = localize_faults(&hal);
    assert_eq!(faults, vec![1_000]);
    assert!(!hal.calls.contains(&Call::OpAbort(Op::Localize)));
    assert_eq!(started(&hal, Behavior::WorkAvoid).first(), Some(&2_000));
}
