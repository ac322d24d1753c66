//! Static polygon obstacles (RVO2's addObstacle semantics). CONTRACT PLACEHOLDER.

use crate::error::InvalidArgument;

/// A set of static polygons, preprocessed for ORCA queries.
#[derive(Clone, Debug, Default)]
pub struct Obstacles {}

impl Obstacles {
    /// No obstacles.
    pub fn empty() -> Self {
        Obstacles {}
    }

    /// Build from polygons (vertices counter-clockwise, like RVO2's
    /// `addObstacle`; a 2-vertex polygon is a segment). Errors name
    /// `obstacles` and the polygon/vertex index.
    pub fn new(polygons: &[Vec<[f64; 2]>]) -> Result<Self, InvalidArgument> {
        let _ = polygons;
        Ok(Obstacles {})
    }

    /// True when there are no obstacles.
    pub fn is_empty(&self) -> bool {
        true
    }
}
