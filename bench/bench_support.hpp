// Shared by the benchmarks: reproducible poses spread over a robot's workspace box.
#pragma once

#include <random>
#include <vector>

#include "cablekit/cablekit.hpp"

namespace cablekit::bench {

/// n poses uniform over the middle 80 % of each coordinate's workspace range (seed 1).
inline std::vector<Pose> poses(const RobotModel& r, int n) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Pose> out;
  for (int t = 0; t < n; ++t) {
    Pose x(r.dof());
    for (int k = 0; k < r.dof(); ++k)
      x[k] =
          r.workspaceMin()[k] + (0.1 + 0.8 * u(rng)) * (r.workspaceMax()[k] - r.workspaceMin()[k]);
    out.push_back(x);
  }
  return out;
}

}  // namespace cablekit::bench
