//! Software prefetch: a hint that data will be read soon, so a team tick can ask for robot
//! `r + 1`'s records while robot `r` runs. With thousands of robots a tick's working set
//! leaves the caches, and each robot's first touch of its records would otherwise be a
//! chain of misses paid one after another (see docs/benchmarks.md, team section).
//!
//! Owns nothing but the hint; it never changes what a program computes.

/// Ask for every cache line of `items` (at most `MAX_LINES`, so a long slice does not flood
/// the memory system) to be brought towards the core.
#[inline]
pub(crate) fn prefetch_slice<T>(items: &[T]) {
    const LINE: usize = 64;
    const MAX_LINES: usize = 32;
    let bytes = std::mem::size_of_val(items).min(LINE * MAX_LINES);
    let base = items.as_ptr().cast::<u8>();
    for off in (0..bytes).step_by(LINE) {
        prefetch_line(base.wrapping_add(off));
    }
}

/// Ask for the cache line holding `value`.
#[inline]
pub(crate) fn prefetch_ref<T>(value: &T) {
    prefetch_line(std::ptr::from_ref(value).cast::<u8>());
}

#[inline(always)]
fn prefetch_line(p: *const u8) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: PREFETCHT0 is a hint with no architectural effect: it does not read the memory
    // into any register, never faults (not even on an unmapped address) and cannot change
    // what the program computes. `_mm_prefetch` is `unsafe` only because it is declared with
    // `#[target_feature(enable = "sse")]`, and SSE is part of the x86_64 baseline.
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p.cast::<i8>());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}
