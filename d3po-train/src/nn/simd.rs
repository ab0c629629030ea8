//! Runtime SIMD dispatch for the trainer's plain loops.
//!
//! The crate is built for baseline x86-64 (SSE2, 4 f32 lanes) so that one
//! binary runs anywhere; [`vectorised`] recompiles a closure with the CPU's
//! wider instruction set (AVX2 on x86-64: 8 lanes) and picks it at run time,
//! through pulp, the dispatcher faer already depends on. LLVM forms no fused
//! multiply-adds without fast-math, so both builds round alike: results are
//! bit-identical whichever path runs.

use pulp::{Arch, Simd, WithSimd};

/// Runs `f` compiled with the CPU's SIMD features enabled. Mark `f`
/// `#[inline(always)]`, and everything it calls too, or it is compiled for
/// the baseline after all.
#[inline(always)]
pub(crate) fn vectorised<R>(f: impl FnOnce() -> R) -> R {
    struct Op<F>(F);
    impl<R, F: FnOnce() -> R> WithSimd for Op<F> {
        type Output = R;
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) -> R {
            (self.0)()
        }
    }
    Arch::new().dispatch(Op(f))
}

/// Clears the upper halves of the vector registers (`vzeroupper`) after a
/// faer product. faer's AVX-512 GEMM kernels return with them dirty, and
/// while they are dirty every SSE instruction of the baseline-compiled code
/// that follows runs many times slower: measured here, 40 calls of f64 `exp`
/// took 0.17 µs before the first faer product and 5.8 µs after it, and the
/// trainer's per-sample loss code, Adam and d3po-infer's policy all suffer
/// alike. Safe: pulp's `V3` token proves the CPU has AVX.
#[inline]
pub(crate) fn clear_upper_vector_state() {
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = pulp::x86::V3::try_new() {
        v3.avx._mm256_zeroupper();
    }
}
