// Pose grids over rectangles, boxes and circles, evaluated on all cores (thesis 2.5, Table 2.1).
#pragma once

#include <array>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "cablekit/kinematics/inverse.hpp"

namespace cablekit {

/// The region a grid samples in its varying pose coordinates.
enum class RegionShape {
  Rectangle,  ///< Two coordinates over [lo, hi].
  Box,        ///< Three coordinates over [lo, hi].
  Circle,     ///< Two coordinates within `radius` of `centre` (sampled on the bounding square).
};

/// How the values of an orientation sweep reduce to one value per grid point.
enum class SweepReduction {
  Worst,  ///< Minimum; NaN if any sample is undefined: the value every swept pose attains (the
          ///< total-orientation workspace of a condition).
  Best,   ///< Maximum over the defined samples; NaN only if none is (some swept pose attains it).
  Mean,   ///< Mean; NaN if any sample is undefined.
};

/// Pose coordinates swept at every grid point (usually the orientation, e.g. theta over
/// [-30, 30] deg); the swept values replace the base pose's and the channel values are reduced.
struct Sweep {
  std::array<int, 3> axes{-1, -1, -1};  ///< Swept pose coordinates (-1: unused).
  std::array<double, 3> lo{}, hi{};     ///< Range of each swept coordinate, ends included.
  std::array<int, 3> points{1, 1, 1};   ///< Samples of each (1: lo only).
  SweepReduction reduction = SweepReduction::Worst;
  /// Number of swept coordinates in use (the leading entries of axes that are >= 0).
  int dimensions() const;
  /// Number of swept poses per grid point (1 without a sweep).
  int size() const;
  /// Value of swept coordinate d at sample i.
  double coordinate(int d, int i) const;
};

/// A grid of poses: two or three pose coordinates vary, the others keep their `base` values.
struct GridSpec {
  RegionShape shape = RegionShape::Rectangle;
  std::array<int, 3> axes{0, 1, 2};  ///< Pose coordinates that vary (2 for Rectangle/Circle).
  Pose base;                         ///< The other coordinates (empty: the robot's home).
  std::array<double, 3> lo{}, hi{};  ///< Rectangle/Box bounds in the varying coordinates.
  std::array<double, 2> centre{};    ///< Circle centre.
  double radius = 0.0;               ///< Circle radius.
  std::array<int, 3> points{101, 101,
                            1};  ///< Samples per varying coordinate, ends included (>= 2).
  bool track_blocks = true;      ///< Place moving blocks by trackingBlocks (else at home).
  Sweep sweep;                   ///< Coordinates swept at every grid point (none by default).

  /// Empty when valid for the robot, otherwise what is wrong.
  std::string validate(const RobotModel& model) const;
  /// Number of varying coordinates (2 or 3).
  int dimensions() const { return shape == RegionShape::Box ? 3 : 2; }
  /// Total number of grid points (inside the region or not).
  int size() const;
  /// Value of varying coordinate d (0..dimensions-1) at sample index i along it.
  double coordinate(int d, int i) const;
  /// Whether grid point `index` lies in the region (always true but for circles).
  bool inside(int index) const;
  /// Pose at grid point `index` (the first varying coordinate runs fastest).
  Pose pose(const RobotModel& model, int index) const;
};

/// Computes `channels` values at a pose from its kinematics (NaN where undefined).
using PoseFunction = std::function<void(const RobotModel& model, const Pose& x,
                                        const KinematicsData& kin, double* out)>;

/// Options of evaluateGrid.
struct GridOptions {
  int threads = 0;                       ///< Worker threads; 0 = all cores.
  std::function<void(double)> progress;  ///< Called with the fraction done (from one thread).
};

/// Values of a PoseFunction over a grid: NaN outside the region or where inverse kinematics fails.
struct GridResult {
  GridSpec spec;
  int channels = 1;
  std::vector<std::string> names;  ///< One name per channel.
  std::vector<double> values;      ///< values[index * channels + channel].
  /// Value of channel c at grid point index.
  double at(int index, int c = 0) const {
    return values[static_cast<size_t>(index * channels + c)];
  }
};

/// Evaluates f on every grid point inside the region, on several threads (one KinematicsData
/// each); with a sweep, at every swept pose of each point, reduced per channel. Throws
/// cablekit::Error when the spec is invalid.
GridResult evaluateGrid(const RobotModel& model, const GridSpec& spec,
                        const std::vector<std::string>& names, const PoseFunction& f,
                        const GridOptions& options = {});

/// Maximum, minimum, mean and standard deviation (n - 1) of a set of values.
struct RegionStatistics {
  double max = 0, min = 0, mean = 0, sd = 0;
  int count = 0;  ///< Finite values used.
};

/// Statistics of channel c over the grid points with finite values, optionally restricted to a
/// disc (centre, radius) in the first two varying coordinates (radius <= 0: the whole grid).
RegionStatistics statistics(const GridResult& r, int c = 0, std::array<double, 2> centre = {0, 0},
                            double radius = 0.0);

/// Area (or volume for boxes) of the grid's region where channel c is finite and >= threshold,
/// by the trapezoidal rule on the grid (exact for the whole rectangle; circles: cells inside).
double regionMeasure(const GridResult& r, int c, double threshold);

/// Writes the grid as CSV: one row per point inside the region, the varying coordinates then the
/// channels (SI units; empty cells for NaN).
void writeCsv(const RobotModel& model, const GridResult& r, std::ostream& out);

}  // namespace cablekit
