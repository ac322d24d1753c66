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

/// `[‖a‖², ‖a‖, ‖b‖², ‖b‖]` of two 2D (`a[4..]`, `b[4..]` unused) or 3D
/// boxes (bounds `[lo₀, hi₀, lo₁, hi₁, lo₂, hi₂]`) as four-lane AVX code, or
/// `None` off the fast range (a bound's magnitude at or above 2^490, or a
/// nonzero one below 2^-480, or an empty component): the same intervals as
/// `norm_sqr` and `norm` bit for bit. Each component's square is
/// `[RD(mig²), RU(mag²)]` (the tight `sqr`), the squares of a box are summed
/// in index order (`RD` / `RU` at each `+`, as `norm_sqr` folds), and the
/// roots are rounded the same way; the two boxes' bounds share the lanes.
/// On the fast range every square and sum is either an exact zero or at
/// least `TINY` and below 2^995, so the FMA residuals and Knuth's TwoSum are
/// exact and the float-only one-ulp steps (`pred_if` / `succ_if`) correct.
#[inline(always)]
pub(crate) fn norms_avx<const D: usize>(a: [f64; 6], b: [f64; 6]) -> Option<[f64; 8]> {
    use std::arch::x86_64::{
        _mm256_max_pd, _mm256_movemask_pd, _mm256_or_pd, _mm256_setr_pd, _mm256_unpackhi_pd,
        _mm256_unpacklo_pd, _CMP_EQ_OQ, _CMP_GE_OQ,
    };
    const BIG: f64 = f64::from_bits(((1023 + 490) as u64) << 52);
    const SMALL: f64 = f64::from_bits(((1023 - 480) as u64) << 52);
    let mut out = [0.0; 8];
    // SAFETY: as in `unit_up4_avx` (AVX and FMA are enabled for this module;
    // the stores are unaligned ones into an eight-f64 array).
    unsafe {
        let zero = _mm256_setzero_pd();
        let sign = _mm256_set1_pd(-0.0);
        let small = _mm256_set1_pd(SMALL);
        let phi = _mm256_set1_pd(PHI);
        // The lanes' [RD(mig²)], [RU(mag²)] and whether they are on the
        // fast range.
        let squares = |lo, hi| {
            let mag = _mm256_max_pd(_mm256_andnot_pd(sign, lo), _mm256_andnot_pd(sign, hi));
            // mig = max(lo, −hi, 0) for lo ≤ hi.
            let mig = _mm256_max_pd(_mm256_max_pd(lo, _mm256_sub_pd(zero, hi)), zero);
            let fine = |m| {
                _mm256_or_pd(
                    _mm256_cmp_pd::<_CMP_GE_OQ>(m, small),
                    _mm256_cmp_pd::<_CMP_EQ_OQ>(m, zero),
                )
            };
            let ok = _mm256_and_pd(
                _mm256_and_pd(
                    _mm256_cmp_pd::<_CMP_LT_OQ>(mag, _mm256_set1_pd(BIG)),
                    _mm256_cmp_pd::<_CMP_GE_OQ>(hi, lo),
                ),
                _mm256_and_pd(fine(mig), fine(mag)),
            );
            // m² one ulp toward dir (−1 down, +1 up) where the exact square
            // lies beyond it (all ≥ 0, so |r| = r in the step).
            let square = |m, dir| {
                let q = _mm256_mul_pd(m, m);
                let e = _mm256_fmsub_pd(m, m, q);
                let step = _mm256_cmp_pd::<_CMP_GT_OQ>(_mm256_mul_pd(e, dir), zero);
                _mm256_add_pd(
                    q,
                    _mm256_and_pd(step, _mm256_mul_pd(dir, _mm256_mul_pd(q, phi))),
                )
            };
            let q_lo = square(mig, _mm256_set1_pd(-1.0));
            let q_hi = square(mag, _mm256_set1_pd(1.0));
            (q_lo, q_hi, ok)
        };
        // Components 0 and 1 of both boxes: lanes a₀ a₁ b₀ b₁.
        let (q_lo, q_hi, ok) = squares(
            _mm256_setr_pd(a[0], a[2], b[0], b[2]),
            _mm256_setr_pd(a[1], a[3], b[1], b[3]),
        );
        // [lo, hi] of a₀, b₀ and of a₁, b₁ (unpack works within each
        // 128-bit half): lanes 0, 2 round down, 1, 3 up.
        let x = _mm256_unpacklo_pd(q_lo, q_hi);
        let y = _mm256_unpackhi_pd(q_lo, q_hi);
        let dir = _mm256_setr_pd(-1.0, 1.0, -1.0, 1.0);
        // r moved one ulp toward dir where the exact value lies beyond it
        // (res·dir > 0: res has the sign of exact − r).
        let toward = |r, res| {
            let step = _mm256_cmp_pd::<_CMP_GT_OQ>(_mm256_mul_pd(res, dir), zero);
            _mm256_add_pd(
                r,
                _mm256_and_pd(step, _mm256_mul_pd(dir, _mm256_mul_pd(r, phi))),
            )
        };
        // Knuth's TwoSum error of s = x + y.
        let sum = |x, y| {
            let s = _mm256_add_pd(x, y);
            let bb = _mm256_sub_pd(s, x);
            let e = _mm256_add_pd(_mm256_sub_pd(x, _mm256_sub_pd(s, bb)), _mm256_sub_pd(y, bb));
            toward(s, e)
        };
        let mut s = sum(x, y);
        let mut ok = ok;
        if D == 3 {
            // Component 2: lanes a₂ · b₂ · (the idle lanes square 0).
            let (q_lo, q_hi, ok2) = squares(
                _mm256_setr_pd(a[4], 0.0, b[4], 0.0),
                _mm256_setr_pd(a[5], 0.0, b[5], 0.0),
            );
            ok = _mm256_and_pd(ok, ok2);
            s = sum(s, _mm256_unpacklo_pd(q_lo, q_hi));
        }
        if _mm256_movemask_pd(ok) != 0b1111 {
            return None;
        }
        let r = _mm256_sqrt_pd(s);
        let r = toward(r, _mm256_fnmadd_pd(r, r, s)); // s − r², sign of √s − r
        _mm256_storeu_pd(out.as_mut_ptr(), s);
        _mm256_storeu_pd(out.as_mut_ptr().add(4), r);
    }
    Some(out)
}
