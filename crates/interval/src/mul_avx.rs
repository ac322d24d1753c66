//! The fast path of interval `×` as 256-bit AVX + FMA vector code: the same
//! arithmetic as the portable `mul_fast` in `arithmetic.rs` (four corner
//! products, FMA residuals, the float-only one-ulp steps of
//! [`crate::rounding::pred_if`]/[`crate::rounding::succ_if`], min/max), with
//! the four lanes in one register and the min/max done horizontally, so about
//! half the instructions of the compiler's version. Compiled only when the
//! target has AVX and FMA (the x86_64 default of this workspace), so the
//! intrinsics below are always available; results are bit for bit those of
//! the portable path (tested in `arithmetic.rs`).

use crate::rounding::{PHI, TINY};
use crate::Interval;
use std::arch::x86_64::{
    __m256d, _mm256_add_pd, _mm256_and_pd, _mm256_andnot_pd, _mm256_castpd256_pd128,
    _mm256_castsi256_pd, _mm256_cmp_pd, _mm256_extractf128_pd, _mm256_fmsub_pd, _mm256_max_pd,
    _mm256_mul_pd, _mm256_or_pd, _mm256_permute2f128_pd, _mm256_permute_pd, _mm256_set1_epi64x,
    _mm256_set1_pd, _mm256_setr_pd, _mm256_setzero_pd, _mm256_sub_pd, _mm256_testc_pd,
    _mm_cvtsd_f64, _CMP_EQ_OQ, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LT_OQ,
};

/// `[a0, a1] × [b0, b1]` on the fast range, or `None` off it (empty or
/// infinite bounds, `0·∞`, tiny or huge products) — the guard of the
/// portable path, lane for lane: each product is either an exact zero (a zero
/// factor, the other finite) or has `TINY ≤ |p| < ∞`, so its FMA residual is
/// exact and the float-only step is a correct one-ulp step.
#[inline(always)]
pub(crate) fn mul_fast_avx(a0: f64, a1: f64, b0: f64, b1: f64) -> Option<Interval> {
    // SAFETY: this module is compiled only with `target_feature = "avx"` and
    // `"fma"` enabled (see its `cfg` in lib.rs), so every intrinsic used here
    // is supported by the target CPU; none touches memory.
    unsafe {
        // Lanes: a0·b0, a1·b0, a0·b1, a1·b1 (the bounds' order within each
        // 128-bit half does not matter: min/max are symmetric and
        // `Interval::raw` folds −0 into +0).
        let a: __m256d = _mm256_setr_pd(a0, a1, a0, a1);
        let b: __m256d = _mm256_setr_pd(b0, b0, b1, b1);
        let p = _mm256_mul_pd(a, b);
        let e = _mm256_fmsub_pd(a, b, p); // a·b − p, exact on the fast range
        let sign = _mm256_set1_pd(-0.0);
        let ap = _mm256_andnot_pd(sign, p); // |p|
        let zero = _mm256_setzero_pd();
        // Lane by lane: `|p| < ∞` (NaN fails every ordered comparison) and
        // either `|p| ≥ TINY` or a zero factor (then, `p` being finite, the
        // other factor is finite and `p = ±0` is exact).
        let ok = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_LT_OQ>(ap, _mm256_set1_pd(f64::INFINITY)),
            _mm256_or_pd(
                _mm256_cmp_pd::<_CMP_GE_OQ>(ap, _mm256_set1_pd(TINY)),
                _mm256_or_pd(
                    _mm256_cmp_pd::<_CMP_EQ_OQ>(a, zero),
                    _mm256_cmp_pd::<_CMP_EQ_OQ>(b, zero),
                ),
            ),
        );
        // All four sign bits of `ok` set.
        if _mm256_testc_pd(ok, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))) == 0 {
            return None;
        }
        // pred_if / succ_if: p ∓ |p|·φ where the residual says p is too high
        // (e < 0) or too low (e > 0); the lower ones negated, `t − p =
        // −(p − t)` exactly, so one max reduction serves both bounds.
        let t = _mm256_mul_pd(ap, _mm256_set1_pd(PHI));
        let neg_lo = _mm256_sub_pd(_mm256_and_pd(t, _mm256_cmp_pd::<_CMP_LT_OQ>(e, zero)), p);
        let hi = _mm256_add_pd(p, _mm256_and_pd(t, _mm256_cmp_pd::<_CMP_GT_OQ>(e, zero)));
        // [max(−lo₀,−lo₂), max(−lo₁,−lo₃), max(hi₀,hi₂), max(hi₁,hi₃)], then
        // neighbours: lane 0 is −min(lo), lane 2 is max(hi).
        let m = _mm256_max_pd(
            _mm256_permute2f128_pd::<0x20>(neg_lo, hi),
            _mm256_permute2f128_pd::<0x31>(neg_lo, hi),
        );
        let m = _mm256_max_pd(m, _mm256_permute_pd::<0b0101>(m));
        // No lane is −0 (an unstepped ±0 product gives `+0 − ±0` and
        // `±0 + +0`, both +0; a stepped one is nonzero), so neither is the
        // max; `0 − max` is −max with a zero as +0: the bounds of
        // `Interval::raw(−max, max)` without its fold.
        Some(Interval::raw_signed(
            0.0 - _mm_cvtsd_f64(_mm256_castpd256_pd128(m)),
            _mm_cvtsd_f64(_mm256_extractf128_pd::<1>(m)),
        ))
    }
}
