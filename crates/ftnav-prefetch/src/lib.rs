//! Cache prefetch hints for stepping many environments in turn.
//!
//! A batch of 1,024 environments holds several megabytes of state, far more than a core's
//! L2 cache, so every environment's step starts with its state out of cache: a few dozen
//! misses to L3, scattered over the environment's fields and its world. Asking for the
//! next environment's lines while the current one steps hides part of that latency
//! (docs/DECISIONS.md, "Prefetching the next environment").
//!
//! A prefetch is only a hint: the instruction never dereferences its address (it cannot
//! fault and no load of the program sees a different value), so it changes no result.
//! Besides the test-only FFI checks, this crate is the workspace's one use of `unsafe`:
//! the intrinsic is an `unsafe fn` on stable Rust, and `std::hint::prefetch_read` is not
//! stable yet. On targets other than x86-64 and AArch64 the hints compile to nothing.

/// Cache line size assumed by the hints (bytes).
pub const LINE: usize = 64;

/// Hints the CPU to load the cache lines of `value` (its `size_of_val` bytes) into L1.
#[inline]
pub fn prefetch<T: ?Sized>(value: &T) {
    prefetch_bytes(
        std::ptr::from_ref(value).cast::<u8>(),
        std::mem::size_of_val(value),
    );
}

/// Hints the CPU to load the cache lines of `items` into L1.
#[inline]
pub fn prefetch_slice<T>(items: &[T]) {
    prefetch_bytes(items.as_ptr().cast::<u8>(), std::mem::size_of_val(items));
}

/// Hints the CPU to load the cache lines covering `len` bytes from `start` into L1.
///
/// Any address is allowed: nothing is read.
#[inline]
pub fn prefetch_bytes(start: *const u8, len: usize) {
    let offset = start as usize % LINE;
    let base = start.wrapping_sub(offset);
    for k in 0..offset.saturating_add(len).div_ceil(LINE) {
        line(base.wrapping_add(k * LINE));
    }
}

#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn line(p: *const u8) {
    // SAFETY: PREFETCHT0 is a hint that does not access memory as far as the program
    // can observe (no fault, no value read), so any address is sound; SSE, which it
    // needs, is part of the x86-64 baseline.
    unsafe { std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p.cast()) }
}

#[cfg(target_arch = "aarch64")]
#[inline(always)]
fn line(p: *const u8) {
    // SAFETY: PRFM is a hint that does not access memory as far as the program can
    // observe (no fault, no value read), so any address is sound.
    unsafe {
        std::arch::asm!("prfm pldl1keep, [{0}]", in(reg) p, options(nostack, readonly, preserves_flags))
    }
}

#[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
#[inline(always)]
fn line(_p: *const u8) {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hints_change_no_value_and_accept_any_address() {
        let data: Vec<u64> = (0..1000).collect();
        prefetch_slice(&data);
        prefetch(&data[..]);
        prefetch_bytes(std::ptr::null(), 4096);
        prefetch_bytes(usize::MAX as *const u8, 1);
        prefetch_bytes(data.as_ptr().cast(), 0);
        assert_eq!(data.iter().sum::<u64>(), 999 * 1000 / 2);
    }
}
