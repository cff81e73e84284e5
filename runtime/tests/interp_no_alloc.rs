//! The interpreter's tick does not allocate once running (docs/ARCHITECTURE.md, invariants):
//! all of a robot's storage is sized by `Interp::new`, so a team of thousands of robots does
//! no heap traffic per tick. Checked with a counting global allocator around `Interp::tick`,
//! over the forager driven by a random sensor history that visits all three states.
//!
//! This binary holds one test so no other test allocates while it counts.

use mindart_lang::ir::Value;
use mindart_lang::pipeline::compile_path;
use mindart_lang::types::Type;
use mindart_runtime::interp::Interp;
use mindart_runtime::scripted::{Script, ScriptedPort};
use mindart_runtime::trace::NoTrace;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::PathBuf;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

/// Counts allocations made by the current thread while `COUNTING` is set.
struct Counting;

fn note_allocation() {
    // `try_with`: during thread teardown the thread-locals may be gone; nothing counts then.
    let _ = COUNTING.try_with(|on| {
        if on.get() {
            let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        }
    });
}

// SAFETY: every method forwards to `System` with the caller's own arguments, so `Counting`
// upholds `GlobalAlloc`'s contract exactly as `System` does; the only addition is a
// thread-local counter with a const initializer, which never allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        // SAFETY: forwarded unchanged (see the impl's comment).
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        // SAFETY: forwarded unchanged.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note_allocation();
        // SAFETY: forwarded unchanged.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Op results that let the forager find targets, home on the landmark and drop (each op's
/// last result repeats).
const SCRIPT: &str = r#"
seed = 7
[[op]]
name = "find_beacon"
results = ["none", "0.3rad", "none"]
[[op]]
name = "localize"
results = [[1.0, 2.0, 0.0], "none"]
[[op]]
name = "sight_landmark"
results = ["0.1rad", "none", "0rad"]
[[op]]
name = "landmark_size"
results = [0.1, 0.2, 0.5]
"#;

#[test]
fn interp_tick_does_not_allocate() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/forager.mbl");
    let c = match compile_path(&path, &[]) {
        Ok(c) => c,
        Err(e) => panic!("{e}"),
    };
    let Some(m) = c.module.as_ref().filter(|_| !c.has_errors()) else {
        panic!("the forager must check clean");
    };
    let script = match Script::parse(SCRIPT) {
        Ok(s) => s,
        Err(e) => panic!("{e:?}"),
    };
    let mut port = match ScriptedPort::new(m, &script) {
        Ok(p) => p,
        Err(e) => panic!("{e:?}"),
    };
    // The port's own record of commands is a test aid that grows; the interpreter is measured.
    port.record = false;
    let mut interp = Interp::new(m);
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut sensors = vec![false; m.platform.sensors.len()];
    let mut states_seen = vec![false; m.states.len()];
    let mut counted = 0;
    for tick in 0..6_000u32 {
        let now = tick * 100;
        // Each bool sensor flips with probability 1/80 per tick (xorshift history): rare enough
        // that the lowest behavior (HeadHome) gets to finish its section now and then.
        for (i, v) in sensors.iter_mut().enumerate() {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            if x.is_multiple_of(80) {
                *v = !*v;
            }
            if m.platform.sensors[i].ty == Type::Bool {
                port.set_sensor(i, Value::Bool(*v));
            }
        }
        port.set_time(now);
        // The first ticks may size what `new` could not know; count from then on.
        let count = tick >= 100;
        COUNTING.with(|c| c.set(count));
        interp.tick(&mut port, now, 100, &mut NoTrace);
        COUNTING.with(|c| c.set(false));
        if count {
            counted += 1;
            states_seen[interp.state()] = true;
        }
    }
    let allocations = ALLOCATIONS.with(|n| n.get());
    assert!(
        states_seen.iter().all(|&s| s),
        "the history must visit every state: {states_seen:?}"
    );
    assert_eq!(allocations, 0, "allocations in {counted} ticks");
}
