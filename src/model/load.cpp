#include "cablekit/model/load.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>

#include "cablekit/error.hpp"
#include "device_reader.hpp"
#include "yaml_context.hpp"

#ifndef CABLEKIT_SOURCE_DATA_DIR
#define CABLEKIT_SOURCE_DATA_DIR ""
#endif
#ifndef CABLEKIT_INSTALL_DATA_DIR
#define CABLEKIT_INSTALL_DATA_DIR ""
#endif

namespace cablekit {

int editDistance(const std::string& a, const std::string& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      const int sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string closestName(const std::string& key, const std::vector<std::string>& valid) {
  std::string best;
  int bestD = 1 << 30;
  for (const auto& v : valid) {
    const int d = editDistance(key, v);
    if (d < bestD) bestD = d, best = v;
  }
  return best;
}

namespace {

using Ctx = detail::YamlContext;
using detail::describeNode;

constexpr double kDeg = std::numbers::pi / 180.0;

/// Reads one YAML mapping, checking its keys against the valid set.
class MapReader {
 public:
  MapReader(const Ctx& ctx, const YAML::Node& node, std::string path,
            std::vector<std::string> valid, const YAML::Node* fallback = nullptr)
      : ctx_(ctx), node_(node), path_(std::move(path)), fallback_(fallback) {
    if (!node.IsMap())
      ctx.fail(node, path_.empty() ? "<top>" : path_,
               "expected a mapping, got " + describeNode(node));
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar()) ctx.fail(it->first, path_, "keys must be plain names");
      const std::string k = it->first.Scalar();
      if (!seen.insert(k).second) ctx.fail(it->first, sub(k), "duplicate key");
      if (std::find(valid.begin(), valid.end(), k) == valid.end()) {
        ctx.fail(it->first, sub(k),
                 fmt::format("unknown key (did you mean '{}'?); valid keys here: {}",
                             closestName(k, valid), fmt::join(valid, ", ")));
      }
    }
  }

  /// The key's path: under this map, or under defaults when the value comes from there.
  std::string sub(const std::string& k) const {
    if (fallback_ && !node_[k] && (*fallback_)[k]) return "defaults." + k;
    return path_.empty() ? k : path_ + "." + k;
  }
  const YAML::Node& node() const { return node_; }
  const Ctx& ctx() const { return ctx_; }

  /// The node for key, from this map or the fallback (defaults); an undefined node if neither.
  YAML::Node get(const std::string& k) const {
    if (node_[k]) return node_[k];
    if (fallback_ && (*fallback_)[k]) return (*fallback_)[k];
    return YAML::Node(YAML::NodeType::Undefined);
  }
  bool has(const std::string& k) const { return static_cast<bool>(get(k)); }

  std::string str(const std::string& k, const std::string& def = {}, bool required = false) const {
    YAML::Node n = get(k);
    if (!n) {
      if (required) missing(k);
      return def;
    }
    if (!n.IsScalar()) ctx_.fail(n, sub(k), "expected text, got " + describeNode(n));
    return n.Scalar();
  }

  double number(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar()) ctx_.fail(n, path, "expected a number, got " + describeNode(n));
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      ctx_.fail(n, path, detail::notANumber(n.Scalar()) + ", got " + describeNode(n));
    }
    if (!std::isfinite(v)) ctx_.fail(n, path, "expected a finite number, got " + describeNode(n));
    return v;
  }

  /// A plain number (SI) under key.
  double num(const std::string& k, double def, bool required = false) const {
    YAML::Node n = get(k);
    if (!n) {
      if (required) missing(k);
      return def;
    }
    return number(n, sub(k));
  }

  /// A quantity given as key (SI) or key<suffix> (scaled by factor), never both.
  double scaled(const std::string& k, const std::string& suffix, double factor, double def,
                bool required) const {
    YAML::Node a = get(k), b = get(k + suffix);
    if (a && b)
      ctx_.fail(b, sub(k + suffix),
                fmt::format("give either '{}' or '{}', not both", k, k + suffix));
    if (a) return number(a, sub(k));
    if (b) return number(b, sub(k + suffix)) * factor;
    if (required) missing(k, k + suffix);
    return def;
  }
  double length(const std::string& k, double def = 0, bool required = false) const {
    return scaled(k, "_mm", 1e-3, def, required);
  }
  double angle(const std::string& k, double def = 0, bool required = false) const {
    return scaled(k, "_deg", kDeg, def, required);
  }
  /// The key as written (k, or k with one of the unit suffixes) and its node.
  std::pair<YAML::Node, std::string> written(const std::string& k) const {
    for (const char* suffix : {"", "_mm", "_deg", "_mm_deg", "_rpm"}) {
      if (YAML::Node n = get(k + suffix)) return {n, sub(k + suffix)};
    }
    return {node_, sub(k)};
  }
  /// Fails at the value of k as written.
  [[noreturn]] void failAt(const std::string& k, const std::string& msg) const {
    const auto [n, path] = written(k);
    ctx_.fail(n, path, msg);
  }
  double positive(const std::string& k, double v) const {
    if (!(v > 0)) failAt(k, fmt::format("must be > 0, got {}", v));
    return v;
  }
  /// A limit > 0 under key (SI) or key<suffix> (scaled by factor); infinity (none) when absent.
  double limit(const std::string& k, const std::string& suffix = {}, double factor = 1.0) const {
    constexpr double kNone = std::numeric_limits<double>::infinity();
    return positive(k, suffix.empty() ? num(k, kNone) : scaled(k, suffix, factor, kNone, false));
  }

  /// A list of numbers.
  std::vector<double> list(const YAML::Node& n, const std::string& path, size_t lo,
                           size_t hi) const {
    if (!n.IsSequence()) ctx_.fail(n, path, "expected a list of numbers, got " + describeNode(n));
    if (n.size() < lo || n.size() > hi) {
      ctx_.fail(n, path,
                lo == hi ? fmt::format("expected {} numbers, got {}", lo, n.size())
                         : fmt::format("expected {} to {} numbers, got {}", lo, hi, n.size()));
    }
    std::vector<double> out;
    for (size_t i = 0; i < n.size(); ++i)
      out.push_back(number(n[i], fmt::format("{}[{}]", path, i)));
    return out;
  }

  /// A 3-vector given as key or key_mm (2 entries allowed when planar, z = 0).
  Vec3 point(const std::string& k, bool planar, const Vec3& def, bool required = false) const {
    YAML::Node a = get(k), b = get(k + "_mm");
    if (a && b)
      ctx_.fail(b, sub(k + "_mm"), fmt::format("give either '{}' or '{}', not both", k, k + "_mm"));
    if (!a && !b) {
      if (required) missing(k, k + "_mm");
      return def;
    }
    const YAML::Node& n = a ? a : b;
    const std::string p = sub(a ? k : k + "_mm");
    auto v = list(n, p, planar ? 2 : 3, 3);
    Vec3 out(v[0], v[1], v.size() == 3 ? v[2] : 0.0);
    if (planar && std::abs(out.z()) > 0) ctx_.fail(n, p, "planar robots need z = 0");
    return b ? Vec3(out * 1e-3) : out;
  }

  /// A direction (unitless, normalised later), 2 or 3 entries when planar.
  Vec3 direction(const std::string& k, bool planar, const Vec3& def) const {
    YAML::Node n = get(k);
    if (!n) return def;
    auto v = list(n, sub(k), planar ? 2 : 3, 3);
    Vec3 out(v[0], v[1], v.size() == 3 ? v[2] : 0.0);
    const double scale = out.cwiseAbs().maxCoeff();
    if (!(scale > 0) || (out / scale).norm() * scale < 1e-12)
      ctx_.fail(n, sub(k), "must be a non-zero vector");
    out /= scale;  // scale first so that huge components do not overflow the norm
    return out.normalized();
  }

  /// A pose as key (SI) or key_mm_deg (translations mm, rotations deg).
  Pose pose(const std::string& k, MotionPattern m, bool required) const {
    YAML::Node a = get(k), b = get(k + "_mm_deg");
    if (a && b)
      ctx_.fail(b, sub(k + "_mm_deg"),
                fmt::format("give either '{}' or '{}', not both", k, k + "_mm_deg"));
    const size_t d = static_cast<size_t>(dof(m));
    if (!a && !b) {
      if (required) missing(k, k + "_mm_deg");
      return Pose::Zero(static_cast<Eigen::Index>(d));
    }
    const YAML::Node& n = a ? a : b;
    const std::string p = sub(a ? k : k + "_mm_deg");
    if (n.IsSequence() && n.size() != d) {
      ctx_.fail(n, p,
                fmt::format("motion pattern {} has {} coordinates ({}), got {}", shortName(m), d,
                            fmt::join(poseCoordinateNames(m), ", "), n.size()));
    }
    auto v = list(n, p, d, d);
    Pose out(static_cast<Eigen::Index>(d));
    const int t = translationDof(m);
    for (size_t i = 0; i < d; ++i) {
      const double f = b ? (static_cast<int>(i) < t ? 1e-3 : kDeg) : 1.0;
      out[static_cast<Eigen::Index>(i)] = v[i] * f;
    }
    return out;
  }

  [[noreturn]] void missing(const std::string& k, const std::string& alt = {}) const {
    ctx_.fail(node_, sub(k),
              alt.empty() ? "missing (required)"
                          : fmt::format("missing (required; give '{}' or '{}')", k, alt));
  }

 private:
  const Ctx& ctx_;
  YAML::Node node_;
  std::string path_;
  const YAML::Node* fallback_;
};

/// The `type` of an exit, attachment or guide mapping, with errors for a missing key (or a typo of
/// it), a non-text value and an unknown type.
std::string typeOf(const Ctx& ctx, const YAML::Node& n, const std::string& path,
                   const std::string& what, const std::vector<std::string>& types) {
  std::string list;
  for (size_t i = 0; i < types.size(); ++i)
    list += (i == 0 ? "" : i + 1 == types.size() ? " or " : ", ") + types[i];
  const YAML::Node t = n["type"];
  if (!t) {
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string k = it->first.IsScalar() ? it->first.Scalar() : "";
      if (k != "type" && editDistance(k, "type") <= 2)
        ctx.fail(it->first, path + "." + k, "unknown key (did you mean 'type'?)");
    }
    ctx.fail(n, path + ".type", fmt::format("missing; expected {}", list));
  }
  if (!t.IsScalar() || t.Scalar().empty())
    ctx.fail(t, path + ".type", fmt::format("expected {}, got {}", list, describeNode(t)));
  const std::string v = t.Scalar();
  if (std::find(types.begin(), types.end(), v) == types.end())
    ctx.fail(t, path + ".type",
             fmt::format("unknown {} type '{}' (did you mean '{}'?); expected {}", what, v,
                         closestName(v, types), list));
  return v;
}

const std::vector<std::string> kCableKeys = {"name",  "exit", "attachment", "f_min",
                                             "f_max", "ea",   "spring",     "winch"};

FrameExit readExit(const MapReader& parent, const std::string& key, bool planar,
                   const std::vector<std::string>& blockNames) {
  YAML::Node n = parent.get(key);
  if (!n) parent.missing(key);
  const Ctx& ctx = parent.ctx();
  const std::string path = parent.sub(key);
  if (!n.IsMap()) ctx.fail(n, path, "expected a mapping, got " + describeNode(n));
  const std::string type = typeOf(ctx, n, path, "exit", {"eyelet", "pulley", "swivel_pulley"});
  FrameExit e;
  std::vector<std::string> valid;
  if (type == "eyelet") {
    valid = {"type", "point", "point_mm", "block"};
    e.type = FrameExit::Type::Eyelet;
  } else if (type == "pulley") {
    valid = {"type", "centre",    "centre_mm",     "radius", "radius_mm",
             "axis", "reference", "reference_deg", "block"};
    e.type = FrameExit::Type::Pulley;
  } else {  // swivel_pulley: typeOf accepts only the three names
    valid = {"type", "point", "point_mm", "radius", "radius_mm", "axis", "block"};
    e.type = FrameExit::Type::SwivelPulley;
  }
  if (planar && e.type == FrameExit::Type::SwivelPulley)
    ctx.fail(n["type"], path + ".type",
             "swivel pulleys are for spatial robots; use type: pulley in a planar robot");
  MapReader r(ctx, n, path, valid);
  if (e.type == FrameExit::Type::Pulley) {
    e.point = r.point("centre", planar, Vec3::Zero(), true);
    e.radius = r.positive("radius", r.length("radius", 0, true));
    e.axis = r.direction("axis", planar, Vec3::UnitZ());
    if (r.has("axis") && planar && r.get("axis").size() == 2)
      ctx.fail(r.get("axis"), r.sub("axis"),
               "a pulley axis needs 3 components ([0,0,1] or [0,0,-1])");
    if (planar && std::abs(std::abs(e.axis.z()) - 1.0) > 1e-12)
      ctx.fail(r.get("axis"), r.sub("axis"),
               "planar robots need pulley axes along z: [0,0,1] or [0,0,-1]");
    if (r.has("reference") && r.has("reference_deg"))
      ctx.fail(r.get("reference_deg"), r.sub("reference_deg"),
               "give either 'reference' or 'reference_deg', not both");
    if (r.has("reference_deg")) {
      const double a = r.angle("reference");
      e.reference = Vec3(std::cos(a), std::sin(a), 0);
    } else {
      e.reference = r.direction("reference", planar, Vec3::UnitX());
    }
    if (std::abs(e.reference.dot(e.axis)) > 1 - 1e-9)
      ctx.fail(n, path + ".reference", "must not be parallel to the pulley axis");
  } else {
    e.point = r.point("point", planar, Vec3::Zero(), true);
    if (e.type == FrameExit::Type::SwivelPulley) {
      e.radius = r.positive("radius", r.length("radius", 0, true));
      if (!r.has("axis")) r.missing("axis");
      e.axis = r.direction("axis", planar, Vec3::UnitZ());
    }
  }
  if (r.has("block")) {
    const std::string b = r.str("block");
    auto it = std::find(blockNames.begin(), blockNames.end(), b);
    if (it == blockNames.end()) {
      ctx.fail(r.get("block"), r.sub("block"),
               blockNames.empty() ? fmt::format("no block '{}': the robot has no blocks", b)
                                  : fmt::format("no block '{}' (did you mean '{}'?)", b,
                                                closestName(b, blockNames)));
    }
    e.block = static_cast<int>(it - blockNames.begin());
  }
  return e;
}

Attachment readAttachment(const MapReader& parent, bool planar) {
  Attachment a;
  YAML::Node n = parent.get("attachment");
  if (!n) return a;  // platform origin
  const Ctx& ctx = parent.ctx();
  const std::string path = parent.sub("attachment");
  if (!n.IsMap()) ctx.fail(n, path, "expected a mapping, got " + describeNode(n));
  const std::string type =
      n["type"] ? typeOf(ctx, n, path, "attachment", {"point", "circle"}) : "point";
  if (type == "point") {
    MapReader r(ctx, n, path, {"type", "point", "point_mm"});
    a.point = r.point("point", planar, Vec3::Zero());
  } else {  // circle: typeOf accepts only point and circle
    MapReader r(ctx, n, path,
                {"type", "centre", "centre_mm", "radius", "radius_mm", "sense", "reference",
                 "reference_deg"});
    a.type = Attachment::Type::Circle;
    a.point = r.point("centre", planar, Vec3::Zero());
    a.radius = r.positive("radius", r.length("radius", 0, true));
    const std::string sense = r.str("sense", "ccw");
    if (sense != "ccw" && sense != "cw")
      ctx.fail(r.get("sense"), r.sub("sense"), "expected ccw or cw, got '" + sense + "'");
    a.ccw = sense == "ccw";
    a.reference = r.angle("reference");
  }
  return a;
}

Cable readCable(const Ctx& ctx, const YAML::Node& n, const std::string& path,
                const YAML::Node* defaults, bool planar,
                const std::vector<std::string>& blockNames) {
  MapReader r(ctx, n, path, kCableKeys, defaults);
  Cable c;
  c.name = r.str("name", "", true);
  if (c.name.empty()) ctx.fail(r.get("name"), r.sub("name"), "must not be empty");
  c.exit = readExit(r, "exit", planar, blockNames);
  c.attachment = readAttachment(r, planar);
  c.f_min = r.num("f_min", 0, true);
  c.f_max = r.num("f_max", 0, true);
  // Where a limit comes from defaults, the message names the cable it was checked for.
  const std::string forCable = fmt::format(" (cable '{}')", c.name);
  if (c.f_min < 0)
    ctx.fail(r.get("f_min"), r.sub("f_min"),
             fmt::format("must be >= 0, got {}{}", c.f_min, n["f_min"] ? "" : forCable));
  if (!(c.f_max > c.f_min))
    ctx.fail(r.get("f_max"), r.sub("f_max"),
             fmt::format("must exceed f_min = {}, got {}{}", c.f_min, c.f_max,
                         n["f_max"] && n["f_min"] ? "" : forCable));
  c.ea = r.num("ea", 0);
  if (c.ea < 0) ctx.fail(r.get("ea"), r.sub("ea"), "must be >= 0 (0 = inextensible)");
  if (YAML::Node s = r.get("spring")) {
    MapReader sr(ctx, s, r.sub("spring"), {"stiffness", "free_length", "free_length_mm"});
    SeriesSpring sp;
    sp.stiffness = sr.positive("stiffness", sr.num("stiffness", 0, true));
    sp.free_length = sr.length("free_length", 0, true);
    if (sp.free_length < 0)
      sr.failAt("free_length", fmt::format("must be >= 0, got {}", sp.free_length));
    c.spring = sp;
  }
  if (YAML::Node w = r.get("winch")) {
    MapReader wr(ctx, w, r.sub("winch"),
                 {"drum_radius", "drum_radius_mm", "gear_ratio", "counts_per_turn", "inertia",
                  "max_torque", "max_speed", "max_speed_rpm", "brake_torque"});
    c.winch.drum_radius = wr.length("drum_radius", 0);
    if (c.winch.drum_radius < 0)
      wr.failAt("drum_radius", fmt::format("must be >= 0, got {}", c.winch.drum_radius));
    c.winch.gear_ratio = wr.num("gear_ratio", 1.0);
    if (!(c.winch.gear_ratio > 0))
      ctx.fail(wr.get("gear_ratio"), wr.sub("gear_ratio"), "must be > 0");
    const double counts = wr.num("counts_per_turn", 0);
    if (counts < 0 || counts != std::floor(counts) || counts > 1e9)
      ctx.fail(wr.get("counts_per_turn"), wr.sub("counts_per_turn"), "must be a whole number >= 0");
    c.winch.counts_per_turn = static_cast<int>(counts);
    c.winch.inertia = wr.num("inertia", 0);
    if (c.winch.inertia < 0) ctx.fail(wr.get("inertia"), wr.sub("inertia"), "must be >= 0");
    c.winch.max_torque = wr.limit("max_torque");
    c.winch.max_speed = wr.limit("max_speed", "_rpm", 2.0 * std::numbers::pi / 60.0);
    c.winch.brake_torque = wr.limit("brake_torque");
  }
  return c;
}

Block readBlock(const Ctx& ctx, const YAML::Node& n, const std::string& path, bool planar) {
  MapReader r(ctx, n, path,
              {"name", "guide", "home", "home_mm", "home_deg", "max_speed", "max_acceleration"});
  Block b;
  b.name = r.str("name", "", true);
  if (b.name.empty()) ctx.fail(r.get("name"), r.sub("name"), "must not be empty");
  YAML::Node g = r.get("guide");
  if (!g) r.missing("guide");
  if (!g.IsMap()) ctx.fail(g, r.sub("guide"), "expected a mapping, got " + describeNode(g));
  const std::string gp = r.sub("guide");
  const std::string type = typeOf(ctx, g, gp, "guide", {"line", "arc"});
  if (type == "line") {
    MapReader gr(ctx, g, gp,
                 {"type", "origin", "origin_mm", "direction", "min", "min_mm", "max", "max_mm"});
    b.guide.type = Guide::Type::Line;
    b.guide.origin = gr.point("origin", planar, Vec3::Zero(), true);
    if (!gr.has("direction")) gr.missing("direction");
    b.guide.direction = gr.direction("direction", planar, Vec3::UnitX());
    if (planar && std::abs(b.guide.direction.z()) > 0)
      ctx.fail(gr.get("direction"), gr.sub("direction"),
               "planar robots need guides in the xy plane (z = 0)");
    b.guide.min = gr.length("min", 0, true);
    b.guide.max = gr.length("max", 0, true);
    if (r.has("home_deg"))
      ctx.fail(r.get("home_deg"), r.sub("home_deg"),
               "a line guide's coordinate is a length: use home or home_mm");
    b.home = r.length("home", 0);
  } else {  // arc: typeOf accepts only line and arc
    MapReader gr(ctx, g, gp,
                 {"type", "centre", "centre_mm", "radius", "radius_mm", "axis", "start", "min",
                  "min_deg", "max", "max_deg"});
    b.guide.type = Guide::Type::Arc;
    b.guide.origin = gr.point("centre", planar, Vec3::Zero(), true);
    b.guide.radius = gr.positive("radius", gr.length("radius", 0, true));
    b.guide.axis = gr.direction("axis", false, Vec3::UnitZ());
    b.guide.direction = gr.direction("start", planar, Vec3::UnitX());
    if (planar && std::abs(std::abs(b.guide.axis.z()) - 1.0) > 1e-12)
      ctx.fail(gr.has("axis") ? gr.get("axis") : g, gr.sub("axis"),
               "planar robots need arc axes along z");
    if (std::abs(b.guide.axis.dot(b.guide.direction)) > 1e-9)
      ctx.fail(gr.has("start") ? gr.get("start") : g, gr.sub("start"),
               "must be orthogonal to the arc axis");
    b.guide.min = gr.angle("min", 0, true);
    b.guide.max = gr.angle("max", 0, true);
    if (r.has("home_mm"))
      ctx.fail(r.get("home_mm"), r.sub("home_mm"),
               "an arc guide's coordinate is an angle: use home or home_deg");
    b.home = r.angle("home", 0);
  }
  b.max_speed = r.limit("max_speed");
  b.max_acceleration = r.limit("max_acceleration");
  if (!(b.guide.min < b.guide.max)) ctx.fail(g, gp, "min must be below max");
  if (b.home < b.guide.min || b.home > b.guide.max)
    r.failAt("home", fmt::format("{} is outside the guide travel [{}, {}]", b.home, b.guide.min,
                                 b.guide.max));
  return b;
}

RobotModel parse(const YAML::Node& root, const Ctx& ctx) {
  MapReader r(
      ctx, root, "",
      {"name", "description", "source", "motion", "gravity", "plane_tilt", "plane_tilt_deg",
       "platform", "home", "home_mm_deg", "workspace", "defaults", "blocks", "cables", "device"});
  RobotSpec s;
  s.name = r.str("name", "", true);
  if (s.name.empty() || !std::all_of(s.name.begin(), s.name.end(), [](char ch) {
        return (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_' || ch == '-';
      }))
    ctx.fail(r.get("name"), "name", "must be non-empty and use only a-z, 0-9, '_' and '-'");
  s.description = r.str("description");
  s.source = r.str("source");
  const std::string motion = r.str("motion", "", true);
  auto m = parseMotionPattern(motion);
  if (!m) {
    std::string lower = motion, upper = motion;
    for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    const std::vector<std::string> names = {
        "planar_point", "planar_rigid", "spatial_point", "spatial_axis", "spatial_rigid", "2T",
        "1R2T",         "3T",           "2R3T",          "3R3T"};
    std::string guess = closestName(lower, names);
    if (editDistance(upper, closestName(upper, names)) < editDistance(lower, guess))
      guess = closestName(upper, names);
    ctx.fail(
        r.get("motion"), "motion",
        fmt::format(
            "unknown motion pattern '{}' (did you mean '{}'?); expected one of planar_point (2T), "
            "planar_rigid (1R2T), spatial_point (3T), spatial_axis (2R3T), spatial_rigid (3R3T)",
            motion, guess));
  }
  s.motion = *m;
  const bool planar = isPlanar(s.motion);
  if (YAML::Node g = r.get("gravity")) {
    auto v = r.list(g, "gravity", 3, 3);
    s.gravity = Vec3(v[0], v[1], v[2]);
  } else {
    s.gravity = Vec3(0, 0, -9.81);
  }
  s.plane_tilt = r.angle("plane_tilt");
  if (std::abs(s.plane_tilt) > std::numbers::pi / 2)
    r.failAt("plane_tilt", "must be within [-90, 90] degrees");
  if (YAML::Node p = r.get("platform")) {
    MapReader pr(ctx, p, "platform", {"mass", "com", "com_mm", "inertia"});
    s.platform.mass = pr.num("mass", 0);
    if (s.platform.mass < 0) ctx.fail(pr.get("mass"), "platform.mass", "must be >= 0");
    s.platform.com = pr.point("com", planar, Vec3::Zero());
    if (YAML::Node in = pr.get("inertia")) {
      auto v = pr.list(in, "platform.inertia", 3, 6);
      if (v.size() != 3 && v.size() != 6)
        ctx.fail(in, "platform.inertia", "expected 3 or 6 numbers");
      Mat3 I = Mat3::Zero();
      I(0, 0) = v[0], I(1, 1) = v[1], I(2, 2) = v[2];
      if (v.size() == 6)
        I(0, 1) = I(1, 0) = v[3], I(0, 2) = I(2, 0) = v[4], I(1, 2) = I(2, 1) = v[5];
      Eigen::SelfAdjointEigenSolver<Mat3> es(I);
      if (es.eigenvalues().minCoeff() < -1e-12)
        ctx.fail(in, "platform.inertia", "must be positive semi-definite");
      s.platform.inertia = I;
    }
  }
  s.home = r.pose("home", s.motion, false);
  YAML::Node ws = r.get("workspace");
  if (!ws) r.missing("workspace");
  {
    MapReader wr(ctx, ws, "workspace", {"min", "min_mm_deg", "max", "max_mm_deg"});
    s.workspace_min = wr.pose("min", s.motion, true);
    s.workspace_max = wr.pose("max", s.motion, true);
    const auto names = poseCoordinateNames(s.motion);
    for (Eigen::Index k = 0; k < s.workspace_min.size(); ++k) {
      if (!(s.workspace_min[k] < s.workspace_max[k]))
        ctx.fail(ws, "workspace",
                 fmt::format("min {} must be below max", names[static_cast<size_t>(k)]));
      if (s.home[k] < s.workspace_min[k] || s.home[k] > s.workspace_max[k])
        ctx.fail(r.has("home") ? r.get("home") : (r.has("home_mm_deg") ? r.get("home_mm_deg") : ws),
                 "home",
                 fmt::format("coordinate {} = {} lies outside the workspace box [{}, {}]",
                             names[static_cast<size_t>(k)], s.home[k], s.workspace_min[k],
                             s.workspace_max[k]));
    }
  }
  YAML::Node defaults = r.get("defaults");
  if (defaults) {
    MapReader dr(ctx, defaults, "defaults", {"f_min", "f_max", "ea", "spring", "winch"});
  }
  std::vector<std::string> blockNames;
  if (YAML::Node bl = r.get("blocks")) {
    if (!bl.IsSequence()) ctx.fail(bl, "blocks", "expected a list, got " + describeNode(bl));
    for (size_t i = 0; i < bl.size(); ++i) {
      Block b = readBlock(ctx, bl[i], fmt::format("blocks[{}]", i), planar);
      if (std::find(blockNames.begin(), blockNames.end(), b.name) != blockNames.end())
        ctx.fail(bl[i]["name"], fmt::format("blocks[{}].name", i),
                 fmt::format("duplicate block name '{}'", b.name));
      blockNames.push_back(b.name);
      s.blocks.push_back(std::move(b));
    }
  }
  YAML::Node cables = r.get("cables");
  if (!cables) r.missing("cables");
  if (!cables.IsSequence())
    ctx.fail(cables, "cables", "expected a list, got " + describeNode(cables));
  if (cables.size() == 0) ctx.fail(cables, "cables", "needs at least one cable");
  if (cables.size() > static_cast<size_t>(kMaxCables))
    ctx.fail(cables, "cables",
             fmt::format("{} cables given, at most {} supported", cables.size(), kMaxCables));
  const int m_dof = dof(s.motion);
  if (static_cast<int>(cables.size()) < m_dof) {
    ctx.fail(cables, "cables",
             fmt::format(
                 "{} cables cannot control the {} DOF of motion pattern {} ({}); at least {} are "
                 "needed, {} for a fully constrained robot",
                 cables.size(), m_dof, fileName(s.motion), shortName(s.motion), m_dof, m_dof + 1));
  }
  for (size_t i = 0; i < cables.size(); ++i) {
    const std::string p = fmt::format("cables[{}]", i);
    Cable c = readCable(ctx, cables[i], p, defaults ? &defaults : nullptr, planar, blockNames);
    for (const auto& o : s.cables)
      if (o.name == c.name)
        ctx.fail(cables[i]["name"], p + ".name", fmt::format("duplicate cable name '{}'", c.name));
    if (!planar && c.exit.type == FrameExit::Type::Pulley)
      ctx.fail(cables[i]["exit"], p + ".exit.type",
               "a fixed-plane pulley cannot follow a spatial platform; use swivel_pulley");
    if (s.motion == MotionPattern::SpatialAxis && c.attachment.point.head<2>().norm() > 0)
      ctx.fail(
          cables[i]["attachment"],
          p + (cables[i]["attachment"]["point_mm"] ? ".attachment.point_mm" : ".attachment.point"),
          "motion pattern spatial_axis (2R3T) spins freely about the platform z axis, so "
          "attachments must lie "
          "on it (x = y = 0)");
    if (!planar && c.attachment.type == Attachment::Type::Circle)
      ctx.fail(cables[i]["attachment"], p + ".attachment.type",
               "circle attachments need a planar motion pattern");
    s.cables.push_back(std::move(c));
  }
  if (r.has("device")) s.device = detail::readDevice(r, s);
  try {
    return RobotModel(std::move(s));
  } catch (const Error& e) {
    throw Error(ctx.file + ": " + e.what());
  }
}

}  // namespace

RobotModel loadRobotFromString(const std::string& yaml, const std::string& origin) {
  Ctx ctx{origin};
  const YAML::Node root = detail::readYamlDocument(yaml, origin, "a robot file");
  if (!root || root.IsNull()) throw Error(origin + ": the file is empty; expected a robot mapping");
  try {
    return parse(root, ctx);
  } catch (const YAML::Exception& e) {
    throw Error(fmt::format("{}:{}:{}: {}", origin, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
}

RobotModel loadRobotFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open robot file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return loadRobotFromString(ss.str(), path);
}

std::string dataDirectory(const std::string& kind) {
  namespace fs = std::filesystem;
  std::vector<std::string> candidates;
  const char* env = std::getenv("CABLEKIT_DATA_DIR");
  for (const char* root : {env ? env : "", CABLEKIT_SOURCE_DATA_DIR, CABLEKIT_INSTALL_DATA_DIR})
    if (*root) candidates.push_back(std::string(root) + "/" + kind);
  for (const auto& c : candidates) {
    std::error_code ec;
    if (fs::is_directory(c, ec)) return c;
  }
  throw Error(fmt::format(
      "built-in {} not found: set CABLEKIT_DATA_DIR to the folder holding {}/ (searched {})", kind,
      kind, candidates.empty() ? "nothing" : fmt::format("{}", fmt::join(candidates, ", "))));
}

std::string robotDataDirectory() {
  return dataDirectory("robots");
}

std::vector<std::string> builtinRobotNames() {
  namespace fs = std::filesystem;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(robotDataDirectory())) {
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string builtinRobotPath(const std::string& name) {
  const auto names = builtinRobotNames();
  if (names.empty()) {
    throw Error(fmt::format(
        "unknown robot '{}': no built-in robots were found in {}; give a path to a .yaml file",
        name, robotDataDirectory()));
  }
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    throw Error(fmt::format(
        "unknown robot '{}' (did you mean '{}'?); built-in robots: {}; or give a path to a "
        ".yaml file",
        name, closestName(name, names), fmt::join(names, ", ")));
  }
  return robotDataDirectory() + "/" + name + ".yaml";
}

RobotModel loadRobot(const std::string& nameOrPath) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const bool looksLikePath = nameOrPath.find('/') != std::string::npos ||
                             nameOrPath.ends_with(".yaml") || nameOrPath.ends_with(".yml");
  if (looksLikePath || fs::is_regular_file(nameOrPath, ec)) return loadRobotFile(nameOrPath);
  return loadRobotFile(builtinRobotPath(nameOrPath));
}

}  // namespace cablekit
