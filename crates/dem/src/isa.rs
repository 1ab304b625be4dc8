//! Which instruction set the hot loops (forces, walls, integration) run in: compiled twice, for
//! the x86-64 baseline (SSE2) and for AVX2, and chosen at run time by what the CPU has, so one
//! binary runs everywhere and uses the wider registers where they exist.
//!
//! The two are bitwise the same. Rust never contracts `a * b + c` into a fused multiply-add
//! (FMA is not enabled here either) and LLVM does not reorder floating-point operations without
//! fast-math flags, so the AVX2 copy performs the same IEEE operations in the same order, some of
//! them side by side in one register; only the count of instructions changes
//! (`tests/engine_isa.rs` compares whole runs field by field, docs/performance.md the counts).

use std::sync::atomic::{AtomicBool, Ordering};

static BASELINE: AtomicBool = AtomicBool::new(false);

/// Runs the baseline copy even on a CPU with AVX2 (process-wide): for checking that the two
/// agree and for measuring what AVX2 gains. The results are the same either way.
pub fn force_baseline(on: bool) {
    BASELINE.store(on, Ordering::Relaxed);
}

/// Whether the AVX2 copy runs.
pub fn uses_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        !BASELINE.load(Ordering::Relaxed) && std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Runs `job` compiled for AVX2 if [`uses_avx2`], else for the baseline. `job` is inlined into
/// both copies (write it as a closure over an `#[inline(always)]` kernel).
#[inline(always)]
pub(crate) fn run<R>(job: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if uses_avx2() {
        // SAFETY: the CPU has AVX2 (checked at run time just above).
        return unsafe { with_avx2(job) };
    }
    job()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn with_avx2<R>(job: impl FnOnce() -> R) -> R {
    job()
}
