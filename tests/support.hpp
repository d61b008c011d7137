// Shared helpers of the test suite.
#pragma once

#include <algorithm>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "cablekit/cablekit.hpp"

namespace cablekit::test {

/// Uniformly random pose inside the robot's workspace box, shrunk about its centre by `shrink`.
inline Pose randomPose(const RobotModel& r, std::mt19937_64& rng, double shrink = 1.0) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Pose p(r.dof());
  for (int k = 0; k < r.dof(); ++k) {
    const double c = 0.5 * (r.workspaceMin()[k] + r.workspaceMax()[k]);
    const double h = 0.5 * (r.workspaceMax()[k] - r.workspaceMin()[k]) * shrink;
    p[k] = c + (2 * u(rng) - 1) * h;
  }
  return p;
}

/// Uniformly random block coordinates within each guide's travel.
inline BlockVector randomBlocks(const RobotModel& r, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  BlockVector s(r.numBlocks());
  for (int k = 0; k < r.numBlocks(); ++k) {
    const Guide& g = r.blocks()[static_cast<size_t>(k)].guide;
    s[k] = g.min + u(rng) * (g.max - g.min);
  }
  return s;
}

/// Central finite-difference Jacobian of the cable lengths with respect to the pose.
inline Eigen::MatrixXd numericLengthJacobian(const RobotModel& r, const Pose& x,
                                             const BlockVector& s, double h = 1e-6) {
  KinematicsData d(r);
  Eigen::MatrixXd J(r.numCables(), r.dof());
  for (int k = 0; k < r.dof(); ++k) {
    Pose xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    inverseKinematics(r, xp, s, d, kLengthsOnly);
    const CableVector lp = d.length;
    inverseKinematics(r, xm, s, d, kLengthsOnly);
    J.col(k) = (lp - d.length) / (2 * h);
  }
  return J;
}

/// The .yaml files in dir, sorted (none when dir does not exist).
inline std::vector<std::filesystem::path> yamlFilesIn(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return out;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".yaml") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

/// The test fixtures (tests/robots/*.yaml, as paths) followed by the built-in robots (names).
inline std::vector<std::string> allRobots() {
  std::vector<std::string> out;
  for (const auto& f : yamlFilesIn(std::string(CABLEKIT_TEST_DATA_DIR) + "/robots"))
    out.push_back(f.string());
  for (const auto& n : builtinRobotNames()) out.push_back(n);
  return out;
}

// iF of a planar point-mass robot by brute force: the 2^m corner wrenches of the tension box,
// their convex hull (Andrew's monotone chain) and the distance of the origin to its edges.
inline double bruteForceIsotropicForce(const Eigen::MatrixXd& A, double f_min, double f_max) {
  const int m = static_cast<int>(A.cols());
  std::vector<Eigen::Vector2d> p;
  for (int mask = 0; mask < (1 << m); ++mask) {
    Eigen::Vector2d w = Eigen::Vector2d::Zero();
    for (int i = 0; i < m; ++i) w += A.col(i).head<2>() * ((mask >> i) & 1 ? f_max : f_min);
    p.push_back(w);
  }
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {  // lower hull
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {  // upper hull
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);  // counter-clockwise, last point = first
  double d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d a = h[i], b = h[(i + 1) % h.size()];
    // Signed distance of the origin to the edge line, positive inside (counter-clockwise hull).
    d = std::min(d, cross(a, b, Eigen::Vector2d::Zero()) / (b - a).norm());
  }
  return std::max(0.0, d);
}

/// The message of the cablekit::Error that f throws ("" when it does not throw).
template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return {};
}

}  // namespace cablekit::test
