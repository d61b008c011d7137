// Task conditions (include/cablekit/design/conditions.hpp; docs/task-design.md).
#include "cablekit/design/conditions.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "cablekit/error.hpp"
#include "cablekit/kinematics/blocks.hpp"
#include "cablekit/kinematics/inverse.hpp"
#include "cablekit/workspace/pose_indices.hpp"

namespace cablekit {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = std::numbers::pi / 180.0;

/// Whether pose coordinate `axis` of the pattern is an angle (given in deg in the grammar).
bool isAngle(MotionPattern m, int axis) {
  return axis >= translationDof(m);
}

/// Splits on commas into numbers; empty on any bad number.
bool numbers(const std::string& s, std::vector<double>& out) {
  out.clear();
  std::stringstream ss(s);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(cell, &used);
    } catch (const std::exception&) {
      return false;
    }
    if (used != cell.size() || !std::isfinite(v)) return false;
    out.push_back(v);
  }
  return !out.empty() && s.back() != ',';
}

bool number(const std::string& s, double& v) {
  std::vector<double> w;
  if (!numbers(s, w) || w.size() != 1) return false;
  v = w[0];
  return true;
}

/// The value of a reduction over the values at a list of points.
double reduce(TaskCondition::Reduction r, const std::vector<double>& v, double threshold) {
  using R = TaskCondition::Reduction;
  if (v.empty()) return kNaN;
  double acc = r == R::Min   ? std::numeric_limits<double>::infinity()
               : r == R::Max ? -std::numeric_limits<double>::infinity()
                             : 0.0;
  int defined = 0, above = 0;
  for (double x : v) {
    if (!std::isfinite(x)) {
      if (r == R::Min || r == R::Mean) return kNaN;
      continue;
    }
    ++defined;
    if (x >= threshold) ++above;
    if (r == R::Min) acc = std::min(acc, x);
    if (r == R::Max) acc = std::max(acc, x);
    if (r == R::Mean) acc += x;
  }
  switch (r) {
    case R::Min:
      return acc;
    case R::Max:
      return defined ? acc : kNaN;
    case R::Mean:
      return acc / static_cast<double>(v.size());
    case R::Measure:
      return static_cast<double>(above) / static_cast<double>(v.size());
  }
  return kNaN;
}

/// The pose index of a condition for a model (its tension bounds, the condition's wrench/box).
PoseIndex conditionIndex(const RobotModel& model, const TaskCondition& c) {
  PoseIndexSettings s = poseIndexSettings(model);
  if (c.wrench.size() == model.dof()) s.wrench = c.wrench;
  if (c.box.size() == model.dof()) s.box = c.box;
  return poseIndex(c.index, s);
}

}  // namespace

const char* toString(TaskCondition::Reduction r) {
  switch (r) {
    case TaskCondition::Reduction::Min:
      return "min";
    case TaskCondition::Reduction::Mean:
      return "mean";
    case TaskCondition::Reduction::Max:
      return "max";
    case TaskCondition::Reduction::Measure:
      return "measure";
  }
  return "?";
}

std::string TaskCondition::validate(MotionPattern motion) const {
  if (std::string why = unknownPoseIndex(index); !why.empty()) return why;
  if (bound == Bound::None && goal == Goal::None)
    return "a condition needs a bound (>= or <=) or a goal (minimise or maximise)";
  if (bound != Bound::None && !std::isfinite(limit)) return "the bound must be finite";
  if (goal != Goal::None && !(weight >= 0 && std::isfinite(weight)))
    return "the weight must be finite and >= 0";
  if (reduction == Reduction::Measure && std::isnan(threshold))
    return "the measure's threshold must be a number";
  const int d = dof(motion);
  if (wrench.size() != 0 && wrench.size() != d)
    return fmt::format("the wrench has {} values, expected {}", wrench.size(), d);
  if (box.size() != 0 && box.size() != d)
    return fmt::format("the box has {} values, expected {}", box.size(), d);
  if (domain == Domain::Region) {
    const int nd = region.dimensions();
    for (int k = 0; k < nd; ++k)
      if (region.axes[static_cast<size_t>(k)] >= d)
        return fmt::format("the region needs {} pose coordinates, the robot has {}", nd, d);
  }
  return {};
}

std::string TaskCondition::text(MotionPattern motion) const {
  std::string s;
  if (goal != Goal::None)
    s += fmt::format("{} {:.12g} ", goal == Goal::Minimise ? "minimise" : "maximise", weight);
  s += index;
  s += std::string(" ") + toString(reduction);
  if (reduction == Reduction::Measure && std::isfinite(threshold))
    s += fmt::format(" above {:.12g}", threshold);
  if (bound != Bound::None)
    s += fmt::format(" {} {:.12g}", bound == Bound::AtLeast ? ">=" : "<=", limit);
  if (domain == Domain::Trajectory) return s + " along trajectory";
  const GridSpec& g = region;
  auto u = [&](int axis) { return isAngle(motion, axis) ? kDeg : 1.0; };
  switch (g.shape) {
    case RegionShape::Rectangle:
      s += fmt::format(" over rect:{:.12g},{:.12g},{:.12g},{:.12g}", g.lo[0] / u(0), g.hi[0] / u(0),
                       g.lo[1] / u(1), g.hi[1] / u(1));
      break;
    case RegionShape::Box:
      s += fmt::format(" over box:{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g}", g.lo[0] / u(0),
                       g.hi[0] / u(0), g.lo[1] / u(1), g.hi[1] / u(1), g.lo[2] / u(2),
                       g.hi[2] / u(2));
      break;
    case RegionShape::Circle:
      s += fmt::format(" over circle:{:.12g},{:.12g},{:.12g}", g.centre[0], g.centre[1], g.radius);
      break;
  }
  s += fmt::format(" points:{}", g.points[0]);
  if (g.sweep.dimensions() > 0) {
    const Sweep& w = g.sweep;
    const char* red = w.reduction == SweepReduction::Worst  ? "worst"
                      : w.reduction == SweepReduction::Best ? "best"
                                                            : "mean";
    const int a = w.axes[0];
    s += fmt::format(" sweep:{},{:.12g},{:.12g},{},{}",
                     poseCoordinateNames(motion)[static_cast<size_t>(a)], w.lo[0] / u(a),
                     w.hi[0] / u(a), w.points[0], red);
  }
  return s;
}

TaskCondition parseTaskCondition(const std::string& text, MotionPattern motion) {
  std::vector<std::string> tok;
  {
    std::stringstream ss(text);
    std::string t;
    while (ss >> t) tok.push_back(t);
  }
  size_t i = 0;
  auto fail = [&](size_t k, const std::string& what) -> void {
    if (k < tok.size())
      throw Error(fmt::format("condition '{}': token {} '{}': {}", text, k + 1, tok[k], what));
    throw Error(fmt::format("condition '{}': ends early: {}", text, what));
  };
  auto num = [&](const std::string& what) {
    double v = 0;
    if (i >= tok.size() || !number(tok[i], v)) fail(i, "expected " + what);
    ++i;
    return v;
  };
  TaskCondition c;
  if (tok.empty()) fail(0, "expected an index, e.g. 'iF >= 5 along trajectory'");
  if (tok[0] == "minimise" || tok[0] == "minimize" || tok[0] == "maximise" ||
      tok[0] == "maximize") {
    c.goal =
        tok[0].starts_with("min") ? TaskCondition::Goal::Minimise : TaskCondition::Goal::Maximise;
    ++i;
    c.weight = num("the goal's weight (a number >= 0)");
    if (!(c.weight >= 0)) fail(i - 1, "the weight must be >= 0");
  }
  if (i >= tok.size()) fail(i, "expected an index name");
  if (const std::string why = unknownPoseIndex(tok[i]); !why.empty()) fail(i, why);
  c.index = tok[i++];
  if (i < tok.size()) {
    const std::string& r = tok[i];
    using R = TaskCondition::Reduction;
    if (r == "min" || r == "mean" || r == "max" || r == "measure") {
      c.reduction = r == "min" ? R::Min : r == "mean" ? R::Mean : r == "max" ? R::Max : R::Measure;
      ++i;
      if (c.reduction == R::Measure && i < tok.size() && tok[i] == "above") {
        ++i;
        c.threshold = num("the measure's threshold (a number)");
      }
    }
  }
  if (i < tok.size() && (tok[i] == ">=" || tok[i] == "<=")) {
    c.bound = tok[i] == ">=" ? TaskCondition::Bound::AtLeast : TaskCondition::Bound::AtMost;
    ++i;
    c.limit = num("the bound (a number)");
  }
  if (i >= tok.size()) fail(i, "expected 'along trajectory' or 'over SHAPE'");
  if (tok[i] == "along") {
    ++i;
    if (i >= tok.size() || tok[i] != "trajectory") fail(i, "expected 'trajectory' after 'along'");
    ++i;
    c.domain = TaskCondition::Domain::Trajectory;
  } else if (tok[i] == "over") {
    ++i;
    c.domain = TaskCondition::Domain::Region;
    GridSpec& g = c.region;
    g.points = {21, 21, 1};
    if (i >= tok.size()) fail(i, "expected rect:..., box:... or circle:... after 'over'");
    const std::string& s = tok[i];
    const auto colon = s.find(':');
    const std::string kind = s.substr(0, colon);
    std::vector<double> v;
    if (colon == std::string::npos || !numbers(s.substr(colon + 1), v))
      fail(i,
           "expected rect:xmin,xmax,ymin,ymax, box:xmin,xmax,ymin,ymax,zmin,zmax or "
           "circle:cx,cy,r (numbers, SI; angles in deg)");
    auto unit = [&](int axis) { return isAngle(motion, axis) ? kDeg : 1.0; };
    if (kind == "rect" || kind == "box") {
      const size_t n = kind == "rect" ? 4 : 6;
      if (v.size() != n) fail(i, fmt::format("{} takes {} numbers, got {}", kind, n, v.size()));
      g.shape = kind == "rect" ? RegionShape::Rectangle : RegionShape::Box;
      for (size_t k = 0; k < n / 2; ++k) {
        const double u = unit(static_cast<int>(k));
        g.lo[k] = v[2 * k] * u, g.hi[k] = v[2 * k + 1] * u;
        if (!(g.lo[k] < g.hi[k])) fail(i, "each lower end must be below its upper end");
      }
      if (kind == "box") g.points = {11, 11, 11};
    } else if (kind == "circle") {
      if (v.size() != 3) fail(i, fmt::format("circle takes 3 numbers, got {}", v.size()));
      g.shape = RegionShape::Circle;
      g.centre = {v[0], v[1]};
      g.radius = v[2];
      if (!(g.radius > 0)) fail(i, "the radius must be > 0");
    } else {
      fail(i, "expected a shape rect:, box: or circle:");
    }
    ++i;
    for (; i < tok.size(); ++i) {
      const std::string& o = tok[i];
      const auto cl = o.find(':');
      const std::string key = o.substr(0, cl);
      const std::string val = cl == std::string::npos ? "" : o.substr(cl + 1);
      if (key == "points") {
        double p = 0;
        if (!number(val, p) || p < 2 || p > 2001 || p != std::floor(p))
          fail(i, "expected points:N with N a whole number in [2, 2001]");
        const int n = static_cast<int>(p);
        g.points = {n, n, g.shape == RegionShape::Box ? n : 1};
      } else if (key == "sweep") {
        const auto comma = val.find(',');
        const std::string name = val.substr(0, comma);
        const auto coords = poseCoordinateNames(motion);
        const auto it = std::find(coords.begin(), coords.end(), name);
        if (it == coords.end())
          fail(i, fmt::format("'{}' is not a pose coordinate ({})", name, fmt::join(coords, ", ")));
        const int axis = static_cast<int>(it - coords.begin());
        std::string rest = comma == std::string::npos ? "" : val.substr(comma + 1);
        SweepReduction red = SweepReduction::Worst;
        for (const auto& [word, r] :
             {std::pair<std::string, SweepReduction>{",worst", SweepReduction::Worst},
              {",best", SweepReduction::Best},
              {",mean", SweepReduction::Mean}})
          if (rest.ends_with(word)) red = r, rest.resize(rest.size() - word.size());
        std::vector<double> w;
        if (!numbers(rest, w) || w.size() != 3 || w[2] < 1 || w[2] != std::floor(w[2]))
          fail(i, fmt::format("expected sweep:{},lo,hi,samples[,worst|best|mean]", name));
        const double u = unit(axis);
        g.sweep.axes = {axis, -1, -1};
        g.sweep.lo = {w[0] * u, 0, 0};
        g.sweep.hi = {w[1] * u, 0, 0};
        g.sweep.points = {static_cast<int>(w[2]), 1, 1};
        g.sweep.reduction = red;
      } else {
        fail(i, "expected points:N or sweep:NAME,lo,hi,samples");
      }
    }
  } else {
    fail(i, "expected 'along trajectory' or 'over SHAPE'");
  }
  if (i < tok.size()) fail(i, "unexpected token after the domain");
  if (const std::string e = c.validate(motion); !e.empty())
    throw Error(fmt::format("condition '{}': {}", text, e));
  return c;
}

std::vector<double> conditionValues(const RobotModel& model, const TaskCondition& c,
                                    const std::vector<Pose>& poses) {
  const PoseIndex pi = conditionIndex(model, c);
  KinematicsData kin(model);
  std::vector<double> out(poses.size(), kNaN);
  for (size_t j = 0; j < poses.size(); ++j) {
    const Pose& x = poses[j];
    if (inverseKinematics(model, x, trackingBlocks(model, x), kin) == KinematicsStatus::Ok)
      pi.f(model, x, kin, &out[j]);
  }
  return out;
}

double conditionValue(const RobotModel& model, const TaskCondition& c,
                      const std::vector<Pose>& trajectory) {
  if (c.domain == TaskCondition::Domain::Trajectory)
    return reduce(c.reduction, conditionValues(model, c, trajectory), c.threshold);
  const PoseIndex pi = conditionIndex(model, c);
  GridOptions o;
  o.threads = 1;  // the optimisers run designs in parallel
  const GridResult r = evaluateGrid(model, c.region, {pi.name}, pi.f, o);
  if (c.reduction == TaskCondition::Reduction::Measure) return regionMeasure(r, 0, c.threshold);
  std::vector<double> v;
  for (int i = 0; i < c.region.size(); ++i)
    if (c.region.inside(i)) v.push_back(r.at(i));
  return reduce(c.reduction, v, c.threshold);
}

ConditionResult conditionResult(const TaskCondition& c, double v, double psi, bool graded) {
  ConditionResult r;
  r.value = v;
  const bool defined = std::isfinite(v);
  if (c.goal != TaskCondition::Goal::None && defined)
    r.term = (c.goal == TaskCondition::Goal::Minimise ? 1.0 : -1.0) * c.weight * v;
  if (c.bound == TaskCondition::Bound::None) {
    if (!defined) r.penalty = psi, r.binding = true;
    return r;
  }
  if (!defined) {
    r.satisfied = false, r.binding = true;
    r.penalty = graded ? 2 * psi : psi;
    return r;
  }
  const double scale = c.limit != 0 ? std::abs(c.limit) : 1.0;
  const double shortfall = c.bound == TaskCondition::Bound::AtLeast ? c.limit - v : v - c.limit;
  r.satisfied = shortfall <= 0;
  r.binding = !r.satisfied || -shortfall <= 0.01 * scale;
  if (!r.satisfied) r.penalty = graded ? psi * (1.0 + std::min(1.0, shortfall / scale)) : psi;
  return r;
}

}  // namespace cablekit
