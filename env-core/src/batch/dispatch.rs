//! The choice of vector extension: the block kernel is compiled three times (baseline, AVX2,
//! AVX-512F) and the widest one the CPU has is picked once at run time. Only plain IEEE
//! additions, multiplications, divisions and comparisons are generated (no fused multiply-add:
//! Rust never contracts), so every choice gives the same bits; the choice only changes the speed.

use super::kernel::{step_chunk_inline, Kernel};
use super::parallel::Chunk;
use crate::model::Dynamics;
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};

/// The widest vector extension the block kernel may use, chosen once at run time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Simd {
    /// The baseline build (SSE2 on x86-64).
    Portable,
    /// 256-bit vectors (x86-64 AVX2).
    Avx2,
    /// 512-bit vectors (x86-64 AVX-512F): a 32-lane block is four registers per field.
    Avx512,
}

/// 0: not yet detected; otherwise 1 + the [`Simd`] index.
static SIMD: AtomicU8 = AtomicU8::new(0);
/// Set by [`force_portable_kernel`].
static FORCE_PORTABLE: AtomicBool = AtomicBool::new(false);

fn detect_simd() -> Simd {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            return Simd::Avx512;
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            return Simd::Avx2;
        }
    }
    Simd::Portable
}

/// The widest vector extension this machine has, whether or not the portable kernel is forced.
pub fn detected_simd() -> Simd {
    match SIMD.load(Ordering::Relaxed) {
        0 => {
            let s = detect_simd();
            SIMD.store(1 + s as u8, Ordering::Relaxed);
            s
        }
        2 => Simd::Avx2,
        3 => Simd::Avx512,
        _ => Simd::Portable,
    }
}

/// The vector extension the stepper uses on this machine (see the module docs: every choice
/// gives the same bits).
pub fn simd() -> Simd {
    if FORCE_PORTABLE.load(Ordering::Relaxed) {
        return Simd::Portable;
    }
    detected_simd()
}

/// Run the baseline (portable) kernel even where a wider one is available; for tests and
/// benchmarks that compare the two. Process-wide.
#[doc(hidden)]
pub fn force_portable_kernel(on: bool) {
    FORCE_PORTABLE.store(on, Ordering::Relaxed);
}

/// Step one chunk, block by block, with the widest kernel the CPU has.
pub(crate) fn step_chunk<D: Dynamics>(k: &Kernel<'_, D>, chunk: Chunk<'_>) {
    match simd() {
        // SAFETY: the CPU has the feature (run-time detection in `simd`).
        #[cfg(target_arch = "x86_64")]
        Simd::Avx512 => unsafe { step_chunk_avx512(k, chunk) },
        // SAFETY: as above.
        #[cfg(target_arch = "x86_64")]
        Simd::Avx2 => unsafe { step_chunk_avx2(k, chunk) },
        _ => step_chunk_inline(k, chunk),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn step_chunk_avx2<D: Dynamics>(k: &Kernel<'_, D>, chunk: Chunk<'_>) {
    step_chunk_inline(k, chunk)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn step_chunk_avx512<D: Dynamics>(k: &Kernel<'_, D>, chunk: Chunk<'_>) {
    step_chunk_inline(k, chunk)
}
