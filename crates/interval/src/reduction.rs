//! Argument reduction modulo π/2 for any double `|x| ≥ 1` (Payne–Hanek),
//! with a proven error bound, so that large trigonometric arguments do not
//! depend on libm's own reduction (whose error there is not documented).
//!
//! `x = m·2^e` (`m < 2^53` an integer). With `2/π = Σ bᵢ 2^-i`, the bits with
//! `i ≤ e − 2` contribute multiples of 4 to `x·2/π` and are dropped; the 256
//! bits `i = e − 1 … e + 254` give, multiplied by `m`, the value
//! `z = x·2/π mod 4` in fixed point with `F = 190` fraction bits. Truncating
//! the tail of 2/π costs `< m·2^-64 < 1` unit of `2^-F` and the final shift
//! `< 1` unit: the computed `Z ≤ z < Z + 2` (units). With `k` the nearest
//! integer, `r' = z − k ∈ [−½, ½]` and `x = (4j + k + r')·π/2`. The magnitude
//! of `r'` is then bounded from its top 64 bits, whose last step exceeds the 2-unit
//! error, and multiplied by a 62-bit π/2 bracket, rounded outward: the reduced argument
//! `r = r'·π/2` lies in the returned `[lo, hi]`, which never contains 0 (for
//! every double `|r| > 10⁻¹⁹`; a bound too close to 0 returns `None`).

/// The first 1344 bits of 2/π after the binary point, most significant first.
const TWO_OVER_PI: [u64; 21] = [
    0xA2F9_836E_4E44_1529,
    0xFC27_57D1_F534_DDC0,
    0xDB62_9599_3C43_9041,
    0xFE51_63AB_DEBB_C561,
    0xB724_6E3A_424D_D2E0,
    0x0649_2EEA_09D1_921C,
    0xFE1D_EB1C_B129_A73E,
    0xE882_35F5_2EBB_4484,
    0xE99C_7026_B45F_7E41,
    0x3991_D639_8353_39F4,
    0x9C84_5F8B_BDF9_283B,
    0x1FF8_97FF_DE05_980F,
    0xEF2F_118B_5A0A_6D1F,
    0x6D36_7ECF_27CB_09B7,
    0x4F46_3F66_9E5F_EA2D,
    0x7527_BAC7_EBE5_F17B,
    0x3D07_39F7_8A52_92EA,
    0x6BFB_5FB1_1F8D_5D08,
    0x5603_3046_FC7B_6BAB,
    0xF0CF_BC20_9AF4_361D,
    0xA9E3_9161_5EE6_1B08,
];

/// Fraction bits of the fixed-point `x·2/π mod 4`.
const FRAC_BITS: i32 = 190;

/// `⌊π/2·2^62⌋`.
const HALF_PI_62: u64 = 0x6487_ED51_10B4_611A;

/// `x = (4j + k + r/(π/2))·π/2` for an integer `j`: `k` in `0..4` and the
/// reduced argument `r ∈ [lo, hi]`, `|r| ≤ π/4·(1 + 2⁻⁵⁰)`, `0 ∉ [lo, hi]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Reduced {
    pub k: u8,
    pub lo: f64,
    pub hi: f64,
}

impl Reduced {
    /// `⌊x / (π/2)⌋ mod 4`.
    pub fn quadrant(self) -> i64 {
        i64::from(self.k) - i64::from(self.hi < 0.0)
    }
}

/// 64 bits of 2/π from bit `i` on (bit 1 has weight 2^-1); bits `i ≤ 0` are 0.
fn bits64(i: i32) -> u64 {
    let p = i - 1;
    if p <= -64 {
        return 0;
    }
    if p < 0 {
        return TWO_OVER_PI[0] >> (-p) as u32;
    }
    let (l, o) = ((p / 64) as usize, (p % 64) as u32);
    let hi = TWO_OVER_PI.get(l).copied().unwrap_or(0);
    let lo = TWO_OVER_PI.get(l + 1).copied().unwrap_or(0);
    if o == 0 {
        hi
    } else {
        (hi << o) | (lo >> (64 - o))
    }
}

/// `2^n` for `−1022 ≤ n ≤ 1023`.
fn pow2(n: i32) -> f64 {
    f64::from_bits(((n + 1023) as u64) << 52)
}

/// `v` rounded down to a double.
fn u128_down(v: u128) -> f64 {
    let f = v as f64;
    if f as u128 > v {
        f.next_down()
    } else {
        f
    }
}

/// `v` rounded up to a double.
fn u128_up(v: u128) -> f64 {
    let f = v as f64;
    if (f as u128) < v {
        f.next_up()
    } else {
        f
    }
}

/// The reduction of a finite `x` with `|x| ≥ 1` (`None` otherwise, or when the
/// bound would reach 0, which no double does).
pub(crate) fn reduce_half_pi(x: f64) -> Option<Reduced> {
    if !x.is_finite() || x.abs() < 1.0 {
        return None;
    }
    let bits = x.to_bits();
    let m = (bits & ((1 << 52) - 1)) | (1 << 52);
    let e = ((bits >> 52) & 0x7FF) as i32 - 1075;
    // B: bits e − 1 … e + 254 of 2/π; P = m·B (5 limbs, most significant first).
    let s = e - 1;
    let b = [bits64(s), bits64(s + 64), bits64(s + 128), bits64(s + 192)];
    let mut p = [0u64; 5];
    let mut carry = 0u128;
    for j in (0..4).rev() {
        let t = u128::from(m) * u128::from(b[j]) + carry;
        p[j + 1] = t as u64;
        carry = t >> 64;
    }
    p[0] = carry as u64;
    // Z = (P >> 64) mod 2^192: two integer bits, then 190 fraction bits.
    let (z0, z1, z2) = (p[1], p[2], p[3]);
    let q = (z0 >> 62) as u8;
    let f0 = z0 & ((1 << 62) - 1);
    let negative = f0 >= 1 << 61;
    // |r'| in units of 2^-190: the fraction, or 2^190 minus it.
    let (r0, r1, r2) = if negative {
        let n = (!((u128::from(f0) << 64) | u128::from(z1)), !z2);
        let (lo, c) = n.1.overflowing_add(1);
        let hi = n.0.wrapping_add(u128::from(c)) & ((1 << 126) - 1);
        ((hi >> 64) as u64, hi as u64, lo)
    } else {
        (f0, z1, z2)
    };
    let k = if negative { (q + 1) & 3 } else { q };
    // Top 64 bits t of the magnitude R: R ∈ [t·2^sh, (t + 1)·2^sh).
    let wide = (u128::from(r0) << 64) | u128::from(r1);
    if wide == 0 {
        return None; // R < 2^64: too close to 0 to certify (no double is)
    }
    let sh = 192 - wide.leading_zeros() as i32 - 64;
    let t = if sh >= 64 {
        (wide >> (sh - 64)) as u64
    } else {
        ((wide << (64 - sh)) | u128::from(r2 >> sh)) as u64
    };
    // The exact magnitude lies in (R − 2, R + 2) ⊂ [(t − 1)·2^sh, (t + 2)·2^sh]
    // (sh ≥ 1, so the step 2^sh covers the 2-unit error).
    // Times π/2 ∈ [C, C + 1]·2^-62: products below 2^128, rounded outward.
    let scale = pow2(sh - FRAC_BITS - 62);
    let t = u128::from(t);
    let mag_lo = u128_down((t - 1) * u128::from(HALF_PI_62)) * scale;
    let mag_hi = u128_up((t + 2) * u128::from(HALF_PI_62 + 1)) * scale;
    let (mut lo, mut hi) = if negative {
        (-mag_hi, -mag_lo)
    } else {
        (mag_lo, mag_hi)
    };
    let mut k = k;
    if x < 0.0 {
        k = (4 - k) & 3;
        (lo, hi) = (-hi, -lo);
    }
    Some(Reduced { k, lo, hi })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn table_starts_with_two_over_pi() {
        // 2/π = 0.6366197723675814; its first 53 bits from the table.
        let lead = TWO_OVER_PI[0] as f64 * pow2(-64); // rounded to nearest
        assert_eq!(lead, std::f64::consts::FRAC_2_PI);
        assert_eq!(bits64(1), TWO_OVER_PI[0]);
        assert_eq!(bits64(0), TWO_OVER_PI[0] >> 1);
        assert_eq!(bits64(65), TWO_OVER_PI[1]);
        assert_eq!(bits64(-100), 0);
        assert_eq!(bits64(2000), 0);
    }

    #[test]
    fn small_arguments_agree_with_direct_reduction() {
        // For moderate x the double computation x − k·π/2 is accurate to far
        // better than the width of the bound for the values below.
        for &x in &[1.0, 1.5, 2.0, 3.0, 10.0, 100.0, -7.25, 1e5, -123_456.789] {
            let red = reduce_half_pi(x).unwrap();
            let kf = (x / FRAC_PI_2).round();
            let r = x - kf * FRAC_PI_2;
            assert_eq!(i64::from(red.k), (kf as i64).rem_euclid(4), "{x}");
            assert!(red.lo <= red.hi && red.hi - red.lo <= 1e-14 * r.abs().max(1e-300));
            assert!(
                (red.lo - r).abs() < 1e-9 && (red.hi - r).abs() < 1e-9,
                "{x}"
            );
            assert!(red.lo.signum() == red.hi.signum());
        }
    }

    #[test]
    fn hardest_double_is_reduced_with_its_sign() {
        // The double closest to a multiple of π/2 relative to its size:
        // x mod π/2 ≈ 4.687e-19 (cos x = −4.6871659242546276e-19).
        let x = 6_381_956_970_095_103.0 * 2f64.powi(797);
        let red = reduce_half_pi(x).unwrap();
        // The double nearest the exact 4.6871659242546276111e-19.
        let exact: f64 = 4.687_165_924_254_628e-19;
        assert!(
            red.lo <= exact.next_up() && exact.next_down() <= red.hi,
            "{red:?}"
        );
        assert!(red.hi - red.lo <= 2.0 * exact * f64::EPSILON);
        assert_eq!(red.k, 1); // cos(π/2 + r) = −sin r < 0
        assert!(reduce_half_pi(0.5).is_none() && reduce_half_pi(f64::NAN).is_none());
    }
}
