// The comparison of planar rigid (1R2T) layouts of thesis 2.5: iF/iF,max, iM/iM,max, iI, P/P_min,
// dexterity and inertial isotropy over the layout's square (Table 2.1, Figs 2.6-2.11).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "cablekit/workspace/grid.hpp"

namespace cablekit {

/// What the comparison of a layout needs besides the model (thesis 2.5, 2.5.4.1).
struct PlanarComparisonSetup {
  double side = 0.0;                 ///< l: the extent of the frame exits (m).
  std::array<double, 2> centre{};    ///< Centre of the exits' bounding square (m).
  double reference_radius = 0.0;     ///< l / 4, the reference circle of Table 2.1 (m).
  double attachment_radius = 0.0;    ///< r of iM,max = 2 r f_max (m).
  double f_max = 0.0;                ///< iF,max = f_max (N), the first cable's.
  double characteristic_length = 0;  ///< L_A of (2.26): (2.16) at an isotropic pose, if any (m).
  double inertial_length = 0.0;      ///< L_Lambda of (2.25) from L_A (m).
};

/// Channel names, in order: "iF", "iM", "iI", "P", "dexterity", "inertial".
const std::vector<std::string>& planarComparisonNames();

/// The layout constants of a planar rigid robot; throws cablekit::Error for other patterns or
/// when the layout centre has no kinematics. L_A is (2.16) at the most dexterous pose of a
/// 101 x 101 grid over the inner 80 % of the square (the isotropic pose where there is one).
PlanarComparisonSetup planarComparisonSetup(const RobotModel& model);

/// The six indices at a pose (thesis 2.3-2.4, 2.13-2.25): tensions 0 <= f <= f_max for iF, iM, iI
/// (footnote 1 of 2.1), f_max = 10 f_min for P (Table 2.1). With reference_only, NaN outside the
/// reference circle.
PoseFunction planarComparisonIndices(const PlanarComparisonSetup& setup, bool reference_only);

/// The points x points grid of the layout's square at orientation theta (rad).
GridSpec planarComparisonSpec(const RobotModel& model, const PlanarComparisonSetup& setup,
                              int points, double theta);

/// The six indices over a points x points grid of the layout's square at orientation theta (rad);
/// with reference_only only the reference circle is evaluated (Table 2.1).
GridResult planarComparisonGrid(const RobotModel& model, const PlanarComparisonSetup& setup,
                                int points, double theta, bool reference_only,
                                const GridOptions& options = {});

/// Thesis Table 2.1 (theta_e = 0): {max, min, mean, sd} per index name for "feriba3", "cddr" and
/// "cdhd"; empty for other robots.
std::vector<std::pair<std::string, std::array<double, 4>>> thesisTable21(const std::string& robot);

}  // namespace cablekit
