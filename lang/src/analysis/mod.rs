//! Hazard analysis over the IR: ceilings and effective priorities, worst-case blocking, and the
//! hazards E0301-E0306 and lints W0410+. Reads only [`crate::ir`]; produces plain data
//! ([`Analysis`]) that `check --report`, the interpreter's soundness tests and the emitter read.
