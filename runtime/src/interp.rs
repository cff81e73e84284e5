//! The interpreter of the IR: one robot, one tick at a time, exactly rule D-1.. of docs/spec.md.
