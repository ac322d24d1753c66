//! One velocity-obstacle cone in `D` dimensions and the depth test that
//! decides whether a velocity lies inside it.
//!
//! A cone is `{v : angle(v − apex, axis) < θ}`, stored as apex, unit axis and
//! (sin θ, cos θ). θ ≤ π/2 always; θ = π/2 (sin 1, cos 0) is the half-space
//! used for overlapping agents, so one representation covers both cases.

use crate::agent::Vector;

/// Relative tolerance of the inside test: a velocity counts as outside a cone
/// when its depth is at most `INSIDE_TOLERANCE · (1 + ‖v − apex‖)`. It absorbs
/// the rounding of candidates computed *on* a cone's surface (≈1e-16 relative)
/// with a wide margin, and is far below any physically meaningful velocity.
pub const INSIDE_TOLERANCE: f64 = 1e-9;

/// A velocity-obstacle cone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Cone<const D: usize> {
    /// Apex (a velocity).
    pub apex: Vector<D>,
    /// Unit axis, pointing from the agent toward the neighbour.
    pub axis: Vector<D>,
    /// sin θ of the half-angle θ ∈ [0, π/2].
    pub sin: f64,
    /// cos θ.
    pub cos: f64,
}

impl<const D: usize> Cone<D> {
    /// Signed depth of `v`: inside, the Euclidean distance to the cone's
    /// surface (> 0); outside, a value ≤ 0.
    ///
    /// With x = v − apex at angle φ from the axis, the distance from an inside
    /// point to the surface is ‖x‖·sin(θ − φ) = sin θ·(x·n) − cos θ·‖x⊥‖ (the
    /// nearest surface point lies on the generator in x's meridian plane since
    /// the cone is convex, θ ≤ π/2). The same expression is ≤ 0 exactly when
    /// φ ≥ θ.
    pub fn depth(&self, v: &Vector<D>) -> f64 {
        let x = v - self.apex;
        let h = x.dot(&self.axis);
        let perp = (x - self.axis * h).norm();
        self.sin * h - self.cos * perp
    }

    /// The tolerance of the inside test at `v` (see [`INSIDE_TOLERANCE`]).
    pub fn tolerance(&self, v: &Vector<D>) -> f64 {
        INSIDE_TOLERANCE * (1.0 + (v - self.apex).norm())
    }

    /// True when `v` is inside the cone by more than the tolerance.
    pub fn penetrated_by(&self, v: &Vector<D>) -> bool {
        // Behind the apex plane the depth is ≤ 0: skip the square roots.
        if (v - self.apex).dot(&self.axis) <= 0.0 {
            return false;
        }
        self.depth(v) > self.tolerance(v)
    }

    /// True for the half-space of an overlapping (or coincident) pair.
    pub fn is_half_space(&self) -> bool {
        self.cos == 0.0
    }

    /// A total order on cones by their numbers, so that pairwise constructions
    /// can be computed in a canonical order independent of neighbour order.
    pub fn canonical_cmp(&self, other: &Self) -> std::cmp::Ordering {
        let lhs = self.apex.iter().chain(self.axis.iter()).chain([&self.sin]);
        let rhs = other
            .apex
            .iter()
            .chain(other.axis.iter())
            .chain([&other.sin]);
        for (a, b) in lhs.zip(rhs) {
            match a.total_cmp(b) {
                std::cmp::Ordering::Equal => continue,
                unequal => return unequal,
            }
        }
        std::cmp::Ordering::Equal
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_is_distance_to_the_edge_inside_a_right_angle_cone() {
        // θ = 45°, axis +x, apex 0: the edges are the lines y = ±x. The point
        // (2, 0.5) is at distance (2 − 0.5)/√2 from y = x and (2 + 0.5)/√2
        // from y = −x; the depth is the smaller one.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let c = Cone::<2> {
            apex: Vector::<2>::zeros(),
            axis: Vector::<2>::new(1.0, 0.0),
            sin: h,
            cos: h,
        };
        let d = c.depth(&Vector::<2>::new(2.0, 0.5));
        assert!((d - 1.5 * h).abs() < 1e-15);
        assert!(c.depth(&Vector::<2>::new(0.5, 2.0)) < 0.0);
        assert!(c.depth(&Vector::<2>::new(-1.0, 0.0)) < 0.0);
    }

    #[test]
    fn half_space_depth_is_the_signed_distance_to_its_plane() {
        let c = Cone::<3> {
            apex: Vector::<3>::new(1.0, 0.0, 0.0),
            axis: Vector::<3>::new(0.0, 0.0, 1.0),
            sin: 1.0,
            cos: 0.0,
        };
        assert_eq!(c.depth(&Vector::<3>::new(5.0, -3.0, 2.0)), 2.0);
        assert_eq!(c.depth(&Vector::<3>::new(5.0, -3.0, -2.0)), -2.0);
        assert!(c.is_half_space());
    }
}
