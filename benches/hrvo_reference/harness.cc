// One HRVO decision per agent from snape/HRVO (built by benches/compare_hrvo.py).
//
// Reads scenes from stdin and prints every agent's new velocity, computed the
// way every step after the library's first one computes it: all preferred
// velocities first (from goals placed along them), then per agent its
// neighbours and Agent::computeNewVelocity(). No update() is called.
//
// Input: the number of scenes, then per scene "n dt" and n lines
// "px py vx vy prefx prefy radius max_speed". Output: n lines "vx vy free"
// per scene (17 significant digits; free is 1 when the velocity is a
// candidate outside every obstacle, 0 when the library's fallback chose it).
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <iosfwd>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#define private public
#define protected public
#include "Simulator.h"
#include "Agent.h"
#include "KdTree.h"
#undef private
#undef protected

// The library's validity test (Agent::computeNewVelocity) for one velocity.
static int is_free(const hrvo::Agent &a, const hrvo::Vector2 &v) {
  for (const hrvo::Agent::VelocityObstacle &o : a.velocityObstacles_) {
    // A margin for candidates computed on an edge (the library skips the
    // obstacles a candidate was built from instead).
    if (hrvo::det(o.side2_, v - o.apex_) < -1e-9 &&
        hrvo::det(o.side1_, v - o.apex_) > 1e-9) {
      return 0;
    }
  }
  return 1;
}

int main() {
  int scenes = 0;
  if (std::scanf("%d", &scenes) != 1) return 1;
  for (int s = 0; s < scenes; ++s) {
    int n = 0;
    double dt = 0.0;
    if (std::scanf("%d %lf", &n, &dt) != 2) return 1;
    hrvo::Simulator sim;
    sim.setTimeStep(dt);
    for (int i = 0; i < n; ++i) {
      double px, py, vx, vy, gx, gy, r, vmax;
      if (std::scanf("%lf %lf %lf %lf %lf %lf %lf %lf", &px, &py, &vx, &vy, &gx,
                     &gy, &r, &vmax) != 8) {
        return 1;
      }
      const double speed = std::sqrt(gx * gx + gy * gy);
      // The goal 1e3 s ahead: computePreferredVelocity() returns the
      // preferred velocity (speed * direction) unchanged up to rounding.
      const std::size_t goal =
          sim.addGoal(hrvo::Vector2(px + 1e3 * gx, py + 1e3 * gy));
      sim.addAgent(hrvo::Vector2(px, py), goal,
                   std::numeric_limits<double>::infinity(),
                   static_cast<std::size_t>(n), r, 0.0, speed, vmax, 0.0,
                   std::numeric_limits<double>::infinity(),
                   hrvo::Vector2(vx, vy), 0.0);
    }
    sim.kdTree_->build();
    for (hrvo::Agent *a : sim.agents_) a->computePreferredVelocity();
    for (hrvo::Agent *a : sim.agents_) {
      a->computeNeighbors();
      a->computeNewVelocity();
    }
    for (hrvo::Agent *a : sim.agents_) {
      std::printf("%.17g %.17g %d\n", a->newVelocity_.getX(),
                  a->newVelocity_.getY(), is_free(*a, a->newVelocity_));
    }
  }
  return 0;
}
