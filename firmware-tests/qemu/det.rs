// A deterministic board stream for `adapter::probe_board`: every answer comes from one
// xorshift32 stream and everything the program passes to the board (commands, op starts,
// trace events) is hashed (FNV-1a over its `Debug` text). `core` only: the same file runs on
// the host (`firmware-tests/tests/qemu_equivalence.rs`) and on a Cortex-M under qemu, so the
// two hashes must agree. One stream per process: callers run one program at a time.
use core::sync::atomic::{AtomicU32, Ordering};
use core::task::Poll;

static STATE: AtomicU32 = AtomicU32::new(0);
static HASH: AtomicU32 = AtomicU32::new(0);
static COUNT: AtomicU32 = AtomicU32::new(0);

/// Start the stream from `seed` and the hash from its offset basis.
pub fn reset(seed: u32) {
    STATE.store(seed | 1, Ordering::Relaxed);
    HASH.store(0x811c_9dc5, Ordering::Relaxed);
    COUNT.store(0, Ordering::Relaxed);
}

/// The next word of the stream.
pub fn word() -> u32 {
    let mut x = STATE.load(Ordering::Relaxed);
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    STATE.store(x, Ordering::Relaxed);
    x
}

/// `(hash, number of things hashed)` so far.
pub fn hash() -> (u32, u32) {
    (HASH.load(Ordering::Relaxed), COUNT.load(Ordering::Relaxed))
}

struct Fnv;

impl core::fmt::Write for Fnv {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let mut h = HASH.load(Ordering::Relaxed);
        for b in s.bytes() {
            h ^= b as u32;
            h = h.wrapping_mul(0x0100_0193);
        }
        HASH.store(h, Ordering::Relaxed);
        Ok(())
    }
}

pub fn sink<T: core::fmt::Debug>(v: T) {
    let _ = core::fmt::write(&mut Fnv, format_args!("{v:?}\n"));
    COUNT.store(
        COUNT.load(Ordering::Relaxed).wrapping_add(1),
        Ordering::Relaxed,
    );
}

pub trait Opaque {
    fn opaque() -> Self;
}
impl Opaque for () {
    fn opaque() {}
}
impl Opaque for bool {
    fn opaque() -> bool {
        word().is_multiple_of(5)
    }
}
impl Opaque for i32 {
    fn opaque() -> i32 {
        (word() % 21) as i32 - 10
    }
}
impl Opaque for u8 {
    fn opaque() -> u8 {
        (word() % 4) as u8
    }
}
impl Opaque for f32 {
    fn opaque() -> f32 {
        (word() >> 8) as f32 / 16_777_216.0
    }
}
impl<T: Opaque> Opaque for Option<T> {
    fn opaque() -> Option<T> {
        if !word().is_multiple_of(4) {
            Some(T::opaque())
        } else {
            None
        }
    }
}
impl<T: Opaque> Opaque for Result<T, ()> {
    fn opaque() -> Result<T, ()> {
        if !word().is_multiple_of(7) {
            Ok(T::opaque())
        } else {
            Err(())
        }
    }
}
impl<T: Opaque> Opaque for Poll<T> {
    fn opaque() -> Poll<T> {
        if word().is_multiple_of(3) {
            Poll::Ready(T::opaque())
        } else {
            Poll::Pending
        }
    }
}
