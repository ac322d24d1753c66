//! From a configured [`Solver`] to its core for one agent, per dimension,
//! with the per-thread scratch buffers the cores reuse.

use crate::agent::{BoxAgent, BoxNeighbor, Decision, PointAgent, PointNeighbor};
use crate::ia::{self, IaScratch};
use crate::method::Solver;
use crate::obstacle_features::{
    box_statics, guard_statics, point_statics, FeatureScratch, Surface,
};
use crate::orca::{self, Obstacles, OrcaScratch};
use crate::vo::{self, VoScratch};
use crate::vs::{self, VsScratch};
use iavoid_interval::Interval;

/// Per-thread buffers reused across the agents of a chunk.
#[derive(Default)]
pub(super) struct Scratch<const D: usize> {
    pub(super) points: Vec<PointNeighbor<D>>,
    pub(super) boxes: Vec<BoxNeighbor<D>>,
    pub(super) slots: Vec<usize>,
    pub(super) found: Vec<(f64, u32)>,
    pub(super) orca: OrcaScratch,
    pub(super) vo: VoScratch,
    pub(super) vs: VsScratch,
    pub(super) ia: IaScratch,
    pub(super) features: FeatureScratch<D>,
}

/// The one dispatch from a configured solver to its core, per dimension.
pub(super) trait Dispatch<const D: usize> {
    /// On the neighbours in `scratch.points`.
    fn point(
        solver: &Solver,
        agent: &PointAgent<D>,
        obstacles: &Obstacles,
        scratch: &mut Scratch<D>,
    ) -> Decision<D>;

    /// On neighbours produced one by one (a world step's search results):
    /// 2D ORCA consumes them directly, the others from `scratch.points`.
    fn point_from(
        solver: &Solver,
        agent: &PointAgent<D>,
        obstacles: &Obstacles,
        neighbors: impl Iterator<Item = PointNeighbor<D>>,
        s: &mut Scratch<D>,
    ) -> Decision<D> {
        Self::point(solver, agent, obstacles, listed(neighbors, s))
    }
}

/// `scratch` with `neighbors` stored in its `points`.
fn listed<const D: usize>(
    neighbors: impl Iterator<Item = PointNeighbor<D>>,
    scratch: &mut Scratch<D>,
) -> &mut Scratch<D> {
    scratch.points.clear();
    scratch.points.extend(neighbors);
    scratch
}

pub(super) struct Dim;

impl Dispatch<2> for Dim {
    fn point(
        solver: &Solver,
        agent: &PointAgent<2>,
        obstacles: &Obstacles,
        s: &mut Scratch<2>,
    ) -> Decision<2> {
        match solver {
            Solver::Vo(p) => vo::vo2_among(agent, &s.points, obstacles, p, &mut s.vo),
            Solver::Orca(p) => orca::orca2(agent, &s.points, obstacles, p, &mut s.orca),
            Solver::Vs(p) => {
                let statics = point_statics(obstacles, agent, &mut s.features);
                let d = vs::vs_among(agent, &s.points, statics, p, &mut s.vs);
                vo::clear_of_obstacles2(agent, d, obstacles, p.core.dt, &mut s.vo)
            }
            Solver::Ia(p) => ia_on_points(agent, obstacles, p, s),
        }
    }

    fn point_from(
        solver: &Solver,
        agent: &PointAgent<2>,
        obstacles: &Obstacles,
        neighbors: impl Iterator<Item = PointNeighbor<2>>,
        s: &mut Scratch<2>,
    ) -> Decision<2> {
        match solver {
            Solver::Orca(p) => orca::orca2_from(agent, neighbors, obstacles, p, &mut s.orca),
            _ => Self::point(solver, agent, obstacles, listed(neighbors, s)),
        }
    }
}

impl Dispatch<3> for Dim {
    fn point(
        solver: &Solver,
        agent: &PointAgent<3>,
        obstacles: &Obstacles,
        s: &mut Scratch<3>,
    ) -> Decision<3> {
        match solver {
            Solver::Vo(p) => vo::vo3_among(agent, &s.points, obstacles.bodies(), p, &mut s.vo),
            Solver::Orca(p) => {
                orca::orca3_among(agent, &s.points, obstacles.bodies(), p, &mut s.orca)
            }
            Solver::Vs(p) => {
                let statics = point_statics(obstacles, agent, &mut s.features);
                let d = vs::vs_among(agent, &s.points, statics, p, &mut s.vs);
                vo::clear_of_obstacles3(agent, d, obstacles.bodies(), p.core.dt, &mut s.vo)
            }
            Solver::Ia(p) => ia_on_points(agent, obstacles, p, s),
        }
    }
}

/// IA from exact state: degenerate boxes around the point estimates (the
/// obstacles' pieces as boxes around an exact position).
fn ia_on_points<const D: usize>(
    agent: &PointAgent<D>,
    obstacles: &Obstacles,
    p: &ia::IaParams,
    s: &mut Scratch<D>,
) -> Decision<D>
where
    Obstacles: Surface<D>,
{
    s.boxes.clear();
    s.boxes.extend(s.points.iter().map(|n| BoxNeighbor {
        rel_position: n.rel_position.map(Interval::point),
        rel_velocity: n.rel_velocity.map(Interval::point),
        radius: Interval::point(n.radius),
    }));
    let agent_position = agent.position;
    let agent = BoxAgent {
        velocity: agent.velocity.map(Interval::point),
        pref_velocity: agent.pref_velocity,
        radius: agent.radius,
        max_speed: agent.max_speed,
        heading: None,
    };
    let position = agent_position.map(Interval::point);
    let statics = box_statics(obstacles, &agent, &position, &mut s.features);
    let d = ia::ia_among(&agent, &s.boxes, statics, p, &mut s.ia);
    Decision {
        velocity: guard_statics(d.velocity, statics, agent.radius, p.dt),
        ..d
    }
}
