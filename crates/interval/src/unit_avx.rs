//! Four lanes of the unit-vector bound `u↑(x, s)` (the fast path of
//! `normalize`, see `vector.rs`) as 256-bit AVX + FMA vector code: the same
//! directed chain as the portable `unit_up_lane`, one lane per register
//! slot, so the four square roots and divisions issue as one `vsqrtpd` and
//! one `vdivpd`. Compiled only when the target has AVX and FMA (like
//! `mul_avx.rs`); results are bit for bit the portable ones (tested in
//! `vector.rs` against the one-bound-at-a-time path).

use crate::rounding::PHI;
use std::arch::x86_64::{
    __m256d, _mm256_add_pd, _mm256_and_pd, _mm256_andnot_pd, _mm256_blendv_pd, _mm256_cmp_pd,
    _mm256_div_pd, _mm256_fmsub_pd, _mm256_fnmadd_pd, _mm256_loadu_pd, _mm256_mul_pd,
    _mm256_set1_pd, _mm256_setzero_pd, _mm256_sqrt_pd, _mm256_storeu_pd, _mm256_sub_pd, _CMP_GT_OQ,
    _CMP_LT_OQ,
};

/// `u↑(xᵢ, sᵢ)` for four lanes on the fast range (`FAST_MIN ≤ |x| ≤
/// FAST_MAX`, `0 ≤ s ≤ FAST_MAX²`, checked by the caller): with `m = |x|`
/// and `σ = −1` for `x > 0`, `+1` for `x < 0`, `den = √(m² + s)` with each
/// of its three steps rounded toward `σ`, and `±(m / den)` rounded up. A
/// step toward `σ` is `r + σ·(r·φ)` where the exact residual lies on `σ`'s
/// side of `r` (`pred_if` / `succ_if`; every `r` here is positive and in
/// their range).
#[inline(always)]
pub(crate) fn unit_up4_avx(x: &[f64; 4], s: &[f64; 4]) -> [f64; 4] {
    let mut out = [0.0; 4];
    // SAFETY: this module is compiled only with `target_feature = "avx"` and
    // `"fma"` enabled (see its `cfg` in lib.rs), so every intrinsic used here
    // is supported; the loads and the store are unaligned ones on four-f64
    // arrays.
    unsafe {
        let x: __m256d = _mm256_loadu_pd(x.as_ptr());
        let s: __m256d = _mm256_loadu_pd(s.as_ptr());
        let zero = _mm256_setzero_pd();
        let m = _mm256_andnot_pd(_mm256_set1_pd(-0.0), x);
        let pos = _mm256_cmp_pd::<_CMP_GT_OQ>(x, zero);
        // blendv takes the second operand where the mask is set.
        let sigma = _mm256_blendv_pd(_mm256_set1_pd(1.0), _mm256_set1_pd(-1.0), pos);
        let phi = _mm256_set1_pd(PHI);
        // r moved toward σ where (x > 0 ? below : above) holds, `below` /
        // `above` comparing the residual `res` (the sign of exact − r) with 0.
        let toward = |r: __m256d, res: __m256d| {
            let below = _mm256_cmp_pd::<_CMP_LT_OQ>(res, zero);
            let above = _mm256_cmp_pd::<_CMP_GT_OQ>(res, zero);
            let step = _mm256_blendv_pd(above, below, pos);
            let delta = _mm256_mul_pd(sigma, _mm256_mul_pd(r, phi));
            _mm256_add_pd(r, _mm256_and_pd(step, delta))
        };
        let p = _mm256_mul_pd(m, m);
        let p = toward(p, _mm256_fmsub_pd(m, m, p)); // m·m − p
        let t = _mm256_add_pd(p, s);
        // Knuth's TwoSum error of t = p + s.
        let bb = _mm256_sub_pd(t, p);
        let et = _mm256_add_pd(_mm256_sub_pd(p, _mm256_sub_pd(t, bb)), _mm256_sub_pd(s, bb));
        let t = toward(t, et);
        let r = _mm256_sqrt_pd(t);
        let den = toward(r, _mm256_fnmadd_pd(r, r, t)); // t − r², sign of √t − r
        let q = _mm256_div_pd(m, den);
        // m − q·den has the sign of m/den − q (den > 0). The quotient is
        // moved toward −σ: up for x > 0, down for x < 0.
        let dir = _mm256_fnmadd_pd(q, den, m);
        let up = _mm256_cmp_pd::<_CMP_GT_OQ>(dir, zero);
        let down = _mm256_cmp_pd::<_CMP_LT_OQ>(dir, zero);
        let step = _mm256_blendv_pd(down, up, pos);
        let delta = _mm256_mul_pd(sigma, _mm256_mul_pd(q, phi));
        let q = _mm256_sub_pd(q, _mm256_and_pd(step, delta));
        // −σ·q: q for x > 0, −q for x < 0 (exact).
        _mm256_storeu_pd(
            out.as_mut_ptr(),
            _mm256_mul_pd(_mm256_sub_pd(zero, sigma), q),
        );
    }
    out
}
