// Adaptive cable-driven designs of thesis ch. 3 (docs/adaptive-design.md): the closed-form design
// relations of the 2-DOF point-mass designs as functions of k = F_REQ / i_F,max, the designs that
// meet a requirement (r_REQ, F_REQ), their robot models and moving-block placement, and the
// dexterity design diagram of the 3-DOF 4-cable square design (Fig. 3.8).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "cablekit/model/robot_model.hpp"
#include "cablekit/types.hpp"
#include "cablekit/workspace/grid.hpp"

namespace cablekit {

// ---------------------------------------------------------------------------------------------
// Closed forms (3 cables, point mass, 0 <= f <= f_max)

/// i_F,max = (sqrt 3 / 2) f_max, thesis (3.6).
double maxIsotropicForce(double f_max);
/// k = F_REQ / i_F,max = 2 F_REQ / (sqrt 3 f_max), thesis (3.8).
double forceRatio(double f_req, double f_max);
/// f_max = 2 F_REQ / (sqrt 3 k), (3.8) solved for f_max.
double maxTensionForRatio(double f_req, double k);
/// i_F,CRIT / i_F,max = (1 - 2 rho) / (rho^2 - rho + 1), rho = r/R in [0, 1/2], thesis (3.7),
/// (A.4).
double traditionalCriticalForceRatio(double r_over_R);
/// (r_REQ/R)_opt = (1/2 - 1/k) + sqrt(1/k^2 - 3/4), thesis (3.8), k in [0, 1] (Fig. 3.3).
double traditionalRadiusRatio(double k);
/// (A_us/A_tot)_opt = pi (r/R)^2 / (3 sqrt 3 / 4) with (3.8) (Fig. 3.4).
double traditionalAreaRatio(double k);

/// The semi-adaptive design of thesis 3.2.3 (Fig. 3.6a) for one k, lengths relative to L.
struct SemiAdaptiveRatios {
  double chi_req = 0;       ///< chi_REQ = pi - asin(k sqrt 3 / 2), (3.14b) (rad).
  double alpha = 0;         ///< alpha = (r_REQ/L)_opt = (2 + sec chi)(tan chi - sec chi), (3.21).
  double h_over_l = 0;      ///< (H/L)_opt = cot(chi/2)/2 + alpha, (3.22).
  double cot_half_chi = 0;  ///< cot(chi_REQ/2), (3.23); P~ = L (1, -cot(chi/2)), (3.19).
  std::array<double, 2> centre{};  ///< (C_REQ/L)_opt = (1, -(cot(chi/2) + alpha)), (3.21c).
  double area_ratio = 0;           ///< A_us/A_tot = pi alpha^2 / (2 (H/L)(1 + alpha)) (Fig. 3.4).
};
/// (3.14b), (3.21)-(3.23) in the k forms of (3.23), k in [0, 1].
SemiAdaptiveRatios semiAdaptiveRatios(double k);

/// Fully-adaptive triangular design, 3.2.2: r_REQ/R_opt = 1/sqrt 2 (R_opt,T = sqrt 2 r_REQ).
inline constexpr double kTriangularRadiusRatio = 0.70710678118654752440;
/// A_us/A_tot = 2 pi / 9 (the hull of the three 2 r_REQ guides has area 9 r_REQ^2 / 2).
inline constexpr double kTriangularAreaRatio = 0.69813170079773183077;

// ---------------------------------------------------------------------------------------------
// Designs for a requirement (3.2.4)

/// The four 3-cable point-mass designs of thesis 3.2.
enum class AdaptiveDesignType {
  Traditional,   ///< Fixed entry points on an equilateral triangle (3.2.1, Fig. 3.2a).
  Triangular,    ///< Fully adaptive, three 2 r_REQ straight guides (3.2.2, Fig. 3.5a).
  Circular,      ///< Fully adaptive, three blocks on one circular guide (3.2.2, Fig. 3.5b).
  SemiAdaptive,  ///< Two fixed upper exits, one lower block on a straight guide (3.2.3, Fig. 3.6a).
};
/// The four types in the order above.
inline constexpr std::array<AdaptiveDesignType, 4> kAdaptiveDesignTypes{
    AdaptiveDesignType::Traditional, AdaptiveDesignType::Triangular, AdaptiveDesignType::Circular,
    AdaptiveDesignType::SemiAdaptive};
/// "traditional", "triangular", "circular", "semi-adaptive".
const char* toString(AdaptiveDesignType t);
/// Parses the names of toString; std::nullopt when unknown.
std::optional<AdaptiveDesignType> parseAdaptiveDesignType(const std::string& s);

/// The design problem (3.1): i_F >= F_REQ in the disc of radius r_REQ, 0 <= f <= f_max.
struct AdaptiveRequirement {
  double r_req = 0.3;  ///< Radius of the required disc (m); the example of 3.2.4: 300 mm.
  double f_req = 50;   ///< Required isotropic force F_REQ (N); 3.2.4: 50 N.
  /// k = F_REQ / i_F,max of the traditional and semi-adaptive designs, in (0, 1); 0 = unset.
  /// The fully-adaptive designs ignore it and take f_max,OPT = 2 F_REQ / sqrt 3 (k = 1).
  double k = 0;
  /// Cable tension limit (N); > 0 fixes f_max (and so k) for every type, overriding k.
  double f_max = 0;
  /// Empty when valid for `type`, else what is wrong.
  std::string validate(AdaptiveDesignType type) const;
};

/// A design of thesis 3.2 with its geometry (SI units). Frame: origin at the centre of the
/// required disc, z up; the upper side of the devices toward +y (docs/adaptive-design.md).
struct AdaptiveDesign {
  AdaptiveDesignType type = AdaptiveDesignType::Traditional;
  double r_req = 0, f_req = 0;
  double k = 0;        ///< F_REQ / i_F,max.
  double f_max = 0;    ///< Cable tension limit (N), (3.8).
  double i_f_max = 0;  ///< (3.6).
  /// Traditional: circumradius of the entry points; triangular: of the guide ends (sqrt 2 r_REQ);
  /// circular: guide radius (r_REQ); semi-adaptive: 0.
  double R = 0;
  double L = 0;  ///< Semi-adaptive: half the distance between the upper exits, r_REQ / alpha.
  double H = 0;  ///< Semi-adaptive: half the distance from the exits' line to the guide, (3.22).
  double chi_req = 0;       ///< Semi-adaptive (3.14b) (rad); else 0.
  double size_ratio = 0;    ///< Fig. 3.3: r_REQ/R (r_REQ/L for the semi-adaptive design).
  double area_total = 0;    ///< A_tot: area of the theoretical workspace (m^2).
  double area_ratio = 0;    ///< Fig. 3.4: A_us/A_tot, A_us = pi r_REQ^2.
  int guides = 0;           ///< Number of guides (0 traditional, 3 triangular, 1 circle, 1 semi).
  double guide_length = 0;  ///< Length of each guide (m): 2 r_REQ, or 2 pi r_REQ for the circle.
};

/// The optimal design of `type` for a requirement: (3.8) traditional, 3.2.2 fully adaptive,
/// (3.21)-(3.23) semi-adaptive. Throws cablekit::Error when the requirement is invalid.
AdaptiveDesign adaptiveDesign(AdaptiveDesignType type, const AdaptiveRequirement& requirement);

/// The design as a robot file (docs/robot-format.md), planar_point, f_min = 0, eyelets; moving
/// blocks on line guides (triangular, semi-adaptive) or arc guides (circular). `name` empty:
/// "design-<type>".
std::string adaptiveDesignYaml(const AdaptiveDesign& design, const std::string& name = "");
/// loadRobotFromString(adaptiveDesignYaml(design)).
RobotModel adaptiveDesignModel(const AdaptiveDesign& design);

/// Block coordinates of a design's model at end-effector position x: trackingBlocks (3.10),
/// (3.24a), and for the circular design (3.11) (cable 1 radial, the others at +-120 deg; at the
/// centre, the home configuration). Allocation-free.
BlockVector adaptiveBlocks(AdaptiveDesignType type, const RobotModel& model,
                           const Pose& x) noexcept;

/// i_F (N) and i_F/i_F,max (channels "iF", "iF_over_iF_max") of a design's model over a grid,
/// blocks placed by adaptiveBlocks (spec.track_blocks is ignored); NaN where kinematics fail.
GridResult adaptiveForceGrid(const AdaptiveDesign& design, const RobotModel& model,
                             const GridSpec& spec, const GridOptions& options = {});

/// Theoretical workspace of a point-mass design: the convex hull of every position its exits can
/// take (fixed exits, both ends of line guides, arcs sampled every 0.25 deg), i.e. the union of the
/// convex hulls of the exits over the blocks' travel (thesis 3.2.1, 3.2.3); counter-clockwise.
std::vector<Vec2> theoreticalWorkspace(const RobotModel& model);
/// Area of a simple polygon (shoelace; positive when counter-clockwise).
double polygonArea(const std::vector<Vec2>& polygon);
/// Whether p lies in the counter-clockwise convex polygon (boundary included).
bool insideConvexPolygon(const std::vector<Vec2>& polygon, const Vec2& p);

/// Sampled curves of Figs 3.3 and 3.4 for k in [0, 1] (traditional and semi-adaptive).
struct AdaptiveDiagramRow {
  double k = 0;
  double traditional_r_over_R = 0, traditional_area_ratio = 0;       // (3.8)
  double semi_r_over_L = 0, semi_h_over_l = 0, semi_area_ratio = 0;  // (3.21)-(3.22)
};
/// `samples` >= 2 rows, k = 0 .. 1 evenly.
std::vector<AdaptiveDiagramRow> adaptiveDesignDiagram(int samples);

// ---------------------------------------------------------------------------------------------
// 3-DOF dexterity: the 4-cable square design of thesis 3.3 (Fig. 3.7a, 3.8)

/// 1R2T robot: pulleys of radius r at (+-L, +-L), a circular platform of radius r, the cables
/// wrapping on both (the Feriba-3 layout of 2.5.1), so each cable is parallel to the line from the
/// platform centre to its pulley centre. f_min = 0, f_max = 1 N.
RobotModel squareDexterityModel(double half_side, double radius);

/// Options of the dexterity diagram.
struct SquareDexterityOptions {
  int arc_samples = 17;     ///< Samples of the critical arc 0 <= phi <= pi/4 before refining.
  double tolerance = 1e-9;  ///< Absolute tolerance on phi (refinement) and on r/L (bisection).
};
/// kappa(A_bar)^-1_min over the disc of radius rho L (rho = r_REQ/L in [0, 1]), thesis (2.13)
/// with L_A = sqrt 2 r (2.16): the minimum on its boundary arc 0 <= phi <= pi/4 (symmetry, and the
/// index decreases away from the centre: checked in the tests against a full grid).
double squareDesignMinDexterity(double r_over_L, const SquareDexterityOptions& options = {});
/// (r_REQ/L)_opt for kappa_REQ^-1 in (min, 1): the largest rho with min dexterity >= kappa_REQ^-1
/// (bisection; Fig. 3.8a). Throws when kappa_REQ^-1 is below the value at rho = 1 or above 1.
double squareDesignRadiusRatio(double kappa_req_inv, const SquareDexterityOptions& options = {});
/// A_us/A_tot = pi rho^2 / 4 of the square design (Fig. 3.8b).
double squareDesignAreaRatio(double r_over_L);
/// One point of Fig. 3.8.
struct DexterityDiagramRow {
  double r_over_L = 0, kappa_min = 0, area_ratio = 0;
};
/// `samples` >= 2 rows, r_REQ/L = 0 .. 1 evenly.
std::vector<DexterityDiagramRow> squareDexterityDiagram(int samples,
                                                        const SquareDexterityOptions& options = {});
/// Fully-adaptive 3-DOF designs of 3.3.2 (Fig. 3.9), isotropic (kappa^-1 = 1) with r_REQ/L = 1:
/// A_us/A_tot = pi/4 (square-like) and 1 (circular).
inline constexpr double kSquareAdaptiveAreaRatio = 0.78539816339744830962;
inline constexpr double kCircularAdaptiveAreaRatio = 1.0;

}  // namespace cablekit
