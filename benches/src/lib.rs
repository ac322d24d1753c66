//! Shared inputs for the criterion benches: RVO2's Circle scenario.
//!
//! RVO2's Circle benchmark: `n` agents evenly on a ring of radius
//! `200·sqrt(n/250)`, each heading for its antipode; dt 0.25, radius 1.5,
//! max speed 2, neighbour distance 15, 10 neighbours, τ = τ_obst = 10.

/// Time step (s).
pub const DT: f64 = 0.25;
/// Agent radius (m).
pub const RADIUS: f64 = 1.5;
/// Speed limit (m/s).
pub const MAX_SPEED: f64 = 2.0;
/// Neighbour search range (m).
pub const NEIGHBOR_DIST: f64 = 15.0;
/// Neighbours considered.
pub const MAX_NEIGHBORS: usize = 10;
/// ORCA time horizon (s).
pub const TIME_HORIZON: f64 = 10.0;

/// Flat `(n, 2)` positions on the ring and the antipodal goals.
///
/// ```
/// let (p, g) = iavoid_benches::circle(250);
/// assert_eq!(p.len(), 500);
/// assert!((p[0] - 200.0).abs() < 1e-12 && (g[0] + 200.0).abs() < 1e-12);
/// ```
pub fn circle(n: usize) -> (Vec<f64>, Vec<f64>) {
    let ring = 200.0 * (n as f64 / 250.0).sqrt();
    let mut pos = Vec::with_capacity(2 * n);
    for i in 0..n {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        pos.extend([ring * a.cos(), ring * a.sin()]);
    }
    let goal = pos.iter().map(|x| -x).collect();
    (pos, goal)
}

/// RVO2's example rule: towards the goal, unit length beyond 1 m.
///
/// ```
/// let v = iavoid_benches::pref_velocities(&[0.0, 0.0], &[3.0, 4.0]);
/// assert!((v[0] - 0.6).abs() < 1e-12 && (v[1] - 0.8).abs() < 1e-12);
/// ```
pub fn pref_velocities(pos: &[f64], goal: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(pos.len());
    for (p, g) in pos.chunks_exact(2).zip(goal.chunks_exact(2)) {
        let (dx, dy) = (g[0] - p[0], g[1] - p[1]);
        let d2 = dx * dx + dy * dy;
        let s = if d2 > 1.0 { 1.0 / d2.sqrt() } else { 1.0 };
        out.extend([dx * s, dy * s]);
    }
    out
}

/// SplitMix64: a deterministic stream of uniform numbers, so bench inputs
/// are seeded without a `rand` dependency.
///
/// ```
/// let mut r = iavoid_benches::SplitMix(7);
/// let x = r.next_f64();
/// assert!((0.0..1.0).contains(&x));
/// assert_eq!(iavoid_benches::SplitMix(7).next_f64(), x);
/// ```
pub struct SplitMix(pub u64);

impl SplitMix {
    /// The next raw 64-bit value.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// The next number in [0, 1) (53 random bits).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The next number in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}
