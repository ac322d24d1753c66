//! Decoding fuzzer bytes into numbers. Exhausted input reads as zeros, so every
//! byte string decodes (and short inputs give small, simple cases).

/// Values worth hitting on purpose: signed zeros, ulps around 1, the
/// boundaries of the interval crate's internal ranges (2^±500 rescaling,
/// 2^19 fast quadrant reduction, exp overflow), extremes and non-finite.
pub const SPECIALS: &[f64] = &[
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    2.0,
    3.0,
    10.0,
    0.1,
    1.0 - f64::EPSILON / 2.0,
    1.0 + f64::EPSILON,
    std::f64::consts::FRAC_PI_2,
    std::f64::consts::PI,
    std::f64::consts::TAU,
    -std::f64::consts::FRAC_PI_2,
    -std::f64::consts::PI,
    709.782712893384,
    -745.1332191019411,
    524_288.0,
    1e-300,
    1e300,
    1e150,
    -1e150,
    1e-150,
    f64::MIN_POSITIVE,
    5e-324,
    -5e-324,
    f64::MAX,
    -f64::MAX,
    f64::EPSILON,
    3.273390607896142e150,  // 2^500
    3.054936363499605e-151, // 2^-500
    1e16,
    9007199254740993.0,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
];

/// A cursor over the fuzzer's bytes.
#[derive(Clone, Debug)]
pub struct Bytes<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Bytes<'a> {
    /// Read from `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Bytes { data, pos: 0 }
    }

    /// The next byte (0 once exhausted).
    pub fn u8(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }

    /// A value below `n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        self.u8() as usize % n
    }

    /// A coin flip.
    pub fn flag(&mut self) -> bool {
        self.u8() & 1 == 1
    }

    /// The next 8 bytes as an `f64` bit pattern (any value, NaN included).
    pub fn raw_f64(&mut self) -> f64 {
        let mut b = [0u8; 8];
        for x in &mut b {
            *x = self.u8();
        }
        f64::from_le_bytes(b)
    }

    /// Any `f64`: a special value, a small dyadic, a short decimal-ish value,
    /// or a raw bit pattern.
    pub fn f64(&mut self) -> f64 {
        match self.u8() % 4 {
            0 => SPECIALS[self.below(SPECIALS.len())],
            1 => f64::from(self.u8() as i8) / 8.0,
            2 => f64::from(i16::from_le_bytes([self.u8(), self.u8()])) / 256.0,
            _ => self.raw_f64(),
        }
    }

    /// A finite `f64` of magnitude at most `limit` (non-finite and larger
    /// values are folded back into range, keeping their sign).
    pub fn finite(&mut self, limit: f64) -> f64 {
        let x = self.f64();
        if x.is_nan() {
            0.0
        } else if x.abs() > limit {
            limit.copysign(x)
        } else {
            x
        }
    }

    /// A finite value in `[0, limit]`.
    pub fn non_negative(&mut self, limit: f64) -> f64 {
        self.finite(limit).abs()
    }
}
