// Property-based fuzzing of the robot-file loader (RapidCheck inside GoogleTest).
//
// The one property: for any text, loadRobotFromString either returns a model that satisfies the
// RobotModel invariants or throws cablekit::Error naming the origin; never another exception, never
// a crash. Inputs: (1) random YAML built from plausible keys and values, (2) random but plausible
// robots, (3) mutations of the fixture and built-in files, (4) the kept corpus tests/corpus/, whose
// files are named ok_*.yaml (must load) or bad_*.yaml (must be rejected).
//
// Reproduce a failure with the seed RapidCheck prints: RC_PARAMS="seed=..." ./cablekit_tests
// --gtest_filter=LoaderFuzz.*; RC_PARAMS="max_success=N" overrides the number of cases.
#include <gtest/gtest.h>
#include <rapidcheck.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <typeinfo>
#include <vector>

#include "cablekit/cablekit.hpp"
#include "support.hpp"

namespace fs = std::filesystem;
using cablekit::Attachment;
using cablekit::FrameExit;
using cablekit::Guide;
using cablekit::RobotModel;
using cablekit::Vec3;

namespace {

constexpr const char* kOrigin = "fuzz.yaml";

// ---------------------------------------------------------------------------------------------
// Invariants of a loaded model.

/// Empty when the model satisfies every invariant; otherwise one line per violation.
std::string invariantViolations(const RobotModel& m) {
  std::ostringstream bad;
  const int n = m.numCables(), dof = m.dof();
  const bool planar = cablekit::isPlanar(m.motion());
  auto unit = [](const Vec3& v) { return v.allFinite() && std::abs(v.norm() - 1.0) < 1e-12; };

  if (n < dof || n > cablekit::kMaxCables)
    bad << "numCables " << n << " outside [" << dof << ", 12]\n";
  if (m.name().empty() || !std::all_of(m.name().begin(), m.name().end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
      }))
    bad << "robot name '" << m.name() << "' is not [a-z0-9_-]+\n";
  if (m.home().size() != dof || m.workspaceMin().size() != dof || m.workspaceMax().size() != dof)
    bad << "pose sizes differ from the DOF\n";
  else {
    if (!m.home().allFinite() || !m.workspaceMin().allFinite() || !m.workspaceMax().allFinite())
      bad << "non-finite home or workspace\n";
    for (int k = 0; k < dof; ++k) {
      if (!(m.workspaceMin()[k] < m.workspaceMax()[k]))
        bad << "workspace min >= max at " << k << "\n";
      if (m.home()[k] < m.workspaceMin()[k] || m.home()[k] > m.workspaceMax()[k])
        bad << "home outside box at " << k << "\n";
    }
  }
  if (!m.gravity().allFinite()) bad << "gravity not finite\n";
  if (!std::isfinite(m.planeTilt()) || std::abs(m.planeTilt()) > std::numbers::pi / 2 + 1e-15)
    bad << "plane tilt " << m.planeTilt() << "\n";
  if (!std::isfinite(m.platform().mass) || m.platform().mass < 0)
    bad << "mass " << m.platform().mass << "\n";
  if (!m.platform().com.allFinite() || !m.platform().inertia.allFinite())
    bad << "com/inertia not finite\n";

  std::set<std::string> blockNames;
  for (const auto& b : m.blocks()) {
    if (b.name.empty() || !blockNames.insert(b.name).second)
      bad << "block name '" << b.name << "' empty or repeated\n";
    const Guide& g = b.guide;
    if (!g.origin.allFinite()) bad << "block " << b.name << " origin not finite\n";
    if (!unit(g.direction))
      bad << "block " << b.name << " direction not unit: |d| = " << g.direction.norm() << "\n";
    if (g.type == Guide::Type::Arc) {
      if (!unit(g.axis)) bad << "block " << b.name << " arc axis not unit\n";
      if (!(std::isfinite(g.radius) && g.radius > 0))
        bad << "block " << b.name << " radius " << g.radius << "\n";
    }
    if (!(std::isfinite(g.min) && std::isfinite(g.max) && g.min < g.max))
      bad << "block " << b.name << " min/max\n";
    if (!(b.home >= g.min && b.home <= g.max))
      bad << "block " << b.name << " home outside travel\n";
    if (!(b.max_speed > 0 && b.max_acceleration > 0))
      bad << "block " << b.name << " axis limits not > 0\n";
  }

  std::set<std::string> cableNames;
  for (int i = 0; i < n; ++i) {
    const auto& c = m.cable(i);
    const std::string w = "cable " + std::to_string(i) + " '" + c.name + "': ";
    if (c.name.empty() || !cableNames.insert(c.name).second) bad << w << "name empty or repeated\n";
    if (!(std::isfinite(c.f_min) && std::isfinite(c.f_max) && c.f_min >= 0 && c.f_min < c.f_max))
      bad << w << "tensions [" << c.f_min << ", " << c.f_max << "]\n";
    if (!(std::isfinite(c.ea) && c.ea >= 0)) bad << w << "ea " << c.ea << "\n";
    const FrameExit& e = c.exit;
    if (!e.point.allFinite()) bad << w << "exit point not finite\n";
    if (e.block < -1 || e.block >= m.numBlocks()) bad << w << "block index " << e.block << "\n";
    if (e.type != FrameExit::Type::Eyelet) {
      if (!(std::isfinite(e.radius) && e.radius > 0))
        bad << w << "pulley radius " << e.radius << "\n";
      if (!unit(e.axis)) bad << w << "axis not unit: |a| = " << e.axis.norm() << "\n";
    }
    if (e.type == FrameExit::Type::Pulley) {
      if (!unit(e.reference))
        bad << w << "reference not unit: |r| = " << e.reference.norm() << "\n";
      if (std::abs(e.reference.dot(e.axis)) > 1e-9)
        bad << w << "reference not orthogonal to the axis\n";
    }
    const Attachment& a = c.attachment;
    if (!a.point.allFinite()) bad << w << "attachment not finite\n";
    if (a.type == Attachment::Type::Circle &&
        !(std::isfinite(a.radius) && a.radius > 0 && std::isfinite(a.reference)))
      bad << w << "circle radius/reference\n";
    if (planar) {
      if (e.type == FrameExit::Type::SwivelPulley) bad << w << "swivel pulley in a planar robot\n";
      if (e.point.z() != 0 || a.point.z() != 0) bad << w << "z != 0 in a planar robot\n";
      if (e.type == FrameExit::Type::Pulley && std::abs(std::abs(e.axis.z()) - 1) > 1e-12)
        bad << w << "planar pulley axis not along z\n";
    } else {
      if (e.type == FrameExit::Type::Pulley) bad << w << "fixed-plane pulley in a spatial robot\n";
      if (a.type == Attachment::Type::Circle) bad << w << "circle attachment in a spatial robot\n";
    }
    if (m.motion() == cablekit::MotionPattern::SpatialAxis &&
        (a.point.x() != 0 || a.point.y() != 0))
      bad << w << "2R3T attachment off the axis\n";
    if (c.spring && !(std::isfinite(c.spring->stiffness) && c.spring->stiffness > 0 &&
                      std::isfinite(c.spring->free_length) && c.spring->free_length >= 0))
      bad << w << "spring\n";
    if (!(std::isfinite(c.winch.drum_radius) && c.winch.drum_radius >= 0 &&
          std::isfinite(c.winch.gear_ratio) && c.winch.gear_ratio > 0 &&
          c.winch.counts_per_turn >= 0 && std::isfinite(c.winch.inertia) && c.winch.inertia >= 0 &&
          c.winch.max_torque > 0 && c.winch.max_speed > 0 && c.winch.brake_torque > 0))
      bad << w << "winch\n";
  }
  return bad.str();
}

/// What loading some text did.
struct Outcome {
  std::optional<RobotModel> model;  ///< Set when it loaded.
  std::string error;                ///< cablekit::Error message when it was rejected.
  std::string other;                ///< Description of any other exception (always a bug).
};

Outcome load(const std::string& text, const std::string& origin = kOrigin) {
  Outcome o;
  try {
    o.model.emplace(cablekit::loadRobotFromString(text, origin));
  } catch (const cablekit::Error& e) {
    o.error = e.what();
    if (o.error.empty()) o.other = "cablekit::Error with an empty message";
  } catch (const std::exception& e) {
    o.other = std::string(typeid(e).name()) + ": " + e.what();
  } catch (...) {
    o.other = "an exception not derived from std::exception";
  }
  return o;
}

/// The property shared by all generated inputs.
void checkLoadProperty(const std::string& text) {
  const Outcome o = load(text);
  RC_TAG(o.model ? "loaded" : "rejected");
  if (!o.other.empty())
    RC_FAIL("loadRobotFromString threw something other than cablekit::Error: " + o.other);
  if (o.model) {
    const std::string v = invariantViolations(*o.model);
    if (!v.empty()) RC_FAIL("a loaded model breaks invariants:\n" + v);
  } else if (o.error.rfind(std::string(kOrigin) + ":", 0) != 0) {
    RC_FAIL("the error does not start with the origin '" + std::string(kOrigin) + ":': " + o.error);
  }
}

/// Runs a property for `cases` cases (RC_PARAMS may override the count and set the seed).
template <typename Testable>
void checkCases(int cases, Testable&& testable) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  rc::detail::TestMetadata md;
  md.id = std::string(info->test_suite_name()) + "/" + info->name();
  md.description = info->name();
  rc::detail::TestParams params = rc::detail::configuration().testParams;
  const char* env = std::getenv("RC_PARAMS");
  if (env == nullptr || std::string(env).find("max_success") == std::string::npos)
    params.maxSuccess = cases;
  // A fixed seed keeps CI reproducible; RC_PARAMS="seed=..." explores others.
  if (env == nullptr || std::string(env).find("seed") == std::string::npos) params.seed = 20261212;
  const auto result = rc::detail::checkTestable(std::forward<Testable>(testable), md, params);
  std::ostringstream ss;
  rc::detail::printResultMessage(result, ss);
  if (!result.template is<rc::detail::SuccessResult>()) FAIL() << ss.str();
  std::cout << ss.str() << "\n";
}

// ---------------------------------------------------------------------------------------------
// Generators.

const std::vector<std::string> kKeys = {"name",           "description",
                                        "source",         "motion",
                                        "gravity",        "plane_tilt",
                                        "plane_tilt_deg", "platform",
                                        "mass",           "com",
                                        "com_mm",         "inertia",
                                        "home",           "home_mm",
                                        "home_deg",       "home_mm_deg",
                                        "workspace",      "min",
                                        "min_mm",         "min_deg",
                                        "min_mm_deg",     "max",
                                        "max_mm",         "max_deg",
                                        "max_mm_deg",     "defaults",
                                        "blocks",         "guide",
                                        "type",           "origin",
                                        "origin_mm",      "direction",
                                        "centre",         "centre_mm",
                                        "radius",         "radius_mm",
                                        "axis",           "start",
                                        "cables",         "exit",
                                        "point",          "point_mm",
                                        "block",          "reference",
                                        "reference_deg",  "attachment",
                                        "sense",          "f_min",
                                        "f_max",          "ea",
                                        "spring",         "stiffness",
                                        "free_length",    "free_length_mm",
                                        "winch",          "drum_radius",
                                        "drum_radius_mm", "gear_ratio",
                                        "counts_per_turn"};

const std::vector<std::string> kWords = {"planar_point",
                                         "planar_rigid",
                                         "spatial_point",
                                         "spatial_axis",
                                         "spatial_rigid",
                                         "2T",
                                         "1R2T",
                                         "3T",
                                         "2R3T",
                                         "3R3T",
                                         "eyelet",
                                         "pulley",
                                         "swivel_pulley",
                                         "point",
                                         "circle",
                                         "line",
                                         "arc",
                                         "ccw",
                                         "cw",
                                         "a",
                                         "b",
                                         "c",
                                         "slider",
                                         "arm",
                                         "t",
                                         "planar",
                                         "spatial"};

/// Scalars that are numbers in some YAML reading but not others, or not numbers at all.
const std::vector<std::string> kOddScalars = {".nan",
                                              ".NaN",
                                              ".inf",
                                              "-.inf",
                                              "+.inf",
                                              ".Inf",
                                              "nan",
                                              "inf",
                                              "1e999",
                                              "-1e999",
                                              "1e-400",
                                              "4.9e-324",
                                              "1.7976931348623157e308",
                                              "-1.7976931348623157e308",
                                              "2.2250738585072014e-308",
                                              "-0",
                                              "-0.0",
                                              "0x1F",
                                              "0o17",
                                              "1_000",
                                              "1,5",
                                              "~",
                                              "null",
                                              "true",
                                              "false",
                                              "yes",
                                              "''",
                                              "\"\"",
                                              "'1'",
                                              "\"2.5\"",
                                              "!!str 3",
                                              "!!float 1",
                                              "!!int 1",
                                              "!!binary aGVsbG8=",
                                              "1e",
                                              "e1",
                                              ".",
                                              "--1",
                                              "+1",
                                              "1.",
                                              ".5",
                                              "00012",
                                              "1e+308",
                                              "9e307",
                                              "123456789012345678901234567890",
                                              "1e-5",
                                              "2147483648",
                                              "4294967296",
                                              "1e9",
                                              "1000000001"};

std::string fmtDouble(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

rc::Gen<std::string> genNumber() {
  return rc::gen::weightedOneOf<std::string>({
      {5, rc::gen::map(rc::gen::inRange(-1500, 1501), [](int i) { return fmtDouble(i / 1000.0); })},
      {2, rc::gen::map(rc::gen::inRange(-20, 21), [](int i) { return std::to_string(i); })},
      {1, rc::gen::map(rc::gen::arbitrary<double>(), fmtDouble)},
      {1, rc::gen::elementOf(kOddScalars)},
  });
}

rc::Gen<std::string> genQuoted() {
  return rc::gen::map(rc::gen::container<std::string>(rc::gen::inRange<char>(32, 127)),
                      [](const std::string& s) {
                        std::string q = "\"";
                        for (char c : s) {
                          if (c == '"' || c == '\\') q += '\\';
                          q += c;
                        }
                        return q + "\"";
                      });
}

rc::Gen<std::string> genIdent() {
  return rc::gen::map(rc::gen::nonEmpty(rc::gen::container<std::string>(
                          rc::gen::elementOf(std::string("abcdefghijklmnopqrstuvwxyz_0")))),
                      [](std::string s) { return s.substr(0, 16); });
}

/// A valid key with one edit (delete, insert, replace, swap, upper-case).
rc::Gen<std::string> genNearMissKey() {
  return rc::gen::exec([] {
    std::string k = *rc::gen::elementOf(kKeys);
    const size_t pos = *rc::gen::inRange<size_t>(0, k.size());
    const char ch = *rc::gen::inRange<char>('a', 'z' + 1);
    switch (*rc::gen::inRange(0, 5)) {
      case 0:
        k.erase(pos, 1);
        break;
      case 1:
        k.insert(pos, 1, ch);
        break;
      case 2:
        k[pos] = ch;
        break;
      case 3:
        if (pos + 1 < k.size()) std::swap(k[pos], k[pos + 1]);
        break;
      default:
        k[pos] = static_cast<char>(std::toupper(static_cast<unsigned char>(k[pos])));
        break;
    }
    return k.empty() ? std::string("x") : k;
  });
}

rc::Gen<std::string> genKey() {
  return rc::gen::weightedOneOf<std::string>({
      {8, rc::gen::elementOf(kKeys)},
      {3, genNearMissKey()},
      {1, genIdent()},
  });
}

rc::Gen<std::string> genScalar() {
  return rc::gen::weightedOneOf<std::string>({
      {5, genNumber()},
      {3, rc::gen::elementOf(kWords)},
      {1, rc::gen::elementOf(kKeys)},
      {1, genQuoted()},
  });
}

std::string genValueText(int depth);

std::string genMapText(int depth) {
  const int n = *rc::gen::inRange(0, 7);
  std::string s = "{";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + *genKey() + ": " + genValueText(depth);
  return s + "}";
}

std::string genListText(int depth, bool maps) {
  const int n = *rc::gen::inRange(0, maps ? 6 : 8);
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + (maps ? genMapText(depth) : *genScalar());
  return s + "]";
}

/// A flow-style YAML value; depth bounds the nesting. Only call inside rc::gen::exec.
std::string genValueText(int depth) {
  const int kind = *rc::gen::inRange(0, depth > 0 ? 10 : 6);
  if (kind < 3) return *genScalar();
  if (kind < 6) return genListText(depth, false);
  if (kind < 8) return genMapText(depth - 1);
  return genListText(depth - 1, true);
}

/// (1) A random document: a block mapping of plausible keys to random values.
rc::Gen<std::string> genRandomDocument() {
  return rc::gen::exec([] {
    std::string s;
    if (*rc::gen::inRange(0, 10) == 0) s += "# a comment\n";
    static const std::vector<std::string> top = {
        "name",       "description",    "source",   "motion", "gravity",
        "plane_tilt", "plane_tilt_deg", "platform", "home",   "home_mm_deg",
        "workspace",  "defaults",       "blocks",   "cables"};
    // Often a plausible head, so that the random part reaches the deeper checks.
    if (*rc::gen::inRange(0, 2) == 0) s += "name: t\nmotion: " + *rc::gen::elementOf(kWords) + "\n";
    const int n = *rc::gen::inRange(0, 14);
    for (int i = 0; i < n; ++i) {
      const std::string k =
          *rc::gen::weightedOneOf<std::string>({{6, rc::gen::elementOf(top)}, {1, genKey()}});
      s += k + ": " +
           (k == "cables" || k == "blocks" ? genListText(*rc::gen::inRange(1, 4), true)
                                           : genValueText(*rc::gen::inRange(0, 4))) +
           "\n";
    }
    return s;
  });
}

// ----- (2) Plausible robots -----

/// A uniform integer in [lo, hi), whatever RapidCheck's current size (gen::inRange shrinks its
/// range with the size). Only call inside rc::gen::exec.
int uni(int lo, int hi) {
  return *rc::gen::resize(100, rc::gen::inRange(lo, hi));
}
size_t uniIndex(size_t n) {
  return *rc::gen::resize(100, rc::gen::inRange<size_t>(0, n));
}
bool oneIn(int n) {
  return uni(0, n) == 0;
}

std::string nice() {
  return fmtDouble(uni(-1500, 1501) / 1000.0);
}

/// Mostly a sane number, sometimes anything.
std::string num() {
  return oneIn(60) ? *genNumber() : nice();
}

std::string positiveNum() {
  return oneIn(60) ? *genNumber() : fmtDouble(uni(1, 2000) / 1000.0);
}

std::string vec(int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + num();
  return s + "]";
}

/// A point: in planar robots 2 entries or 3 with z = 0 (rarely not), else 3 (rarely 2).
std::string pointText(bool planar) {
  const int r = uni(0, 40);
  if (planar) {
    if (r < 25) return vec(2);
    if (r < 39) return "[" + num() + ", " + num() + ", 0]";
    return vec(3);
  }
  return r == 0 ? vec(2) : vec(3);
}

std::string directionText(bool planar) {
  const int r = uni(0, 10);
  if (r < 5)
    return planar ? *rc::gen::elementOf(
                        std::vector<std::string>{"[1, 0]", "[0, 1]", "[1, 1, 0]", "[-1, 0]"})
                  : *rc::gen::elementOf(std::vector<std::string>{"[0, 0, 1]", "[0, 0, -1]",
                                                                 "[1, 0, 0]", "[0, 1, 1]"});
  return planar && r < 9 ? vec(2) : vec(3);
}

rc::Gen<std::string> genRobot() {
  return rc::gen::exec([] {
    static const std::vector<std::string> motions = {
        "planar_point", "planar_rigid", "spatial_point", "spatial_axis", "spatial_rigid", "2T",
        "1R2T",         "3T",           "2R3T",          "3R3T"};
    const std::string motion =
        oneIn(40) ? std::string("planar_pont") : *rc::gen::elementOf(motions);
    const auto mp = cablekit::parseMotionPattern(motion);
    const bool planar = mp ? cablekit::isPlanar(*mp) : true;
    const int d = mp ? cablekit::dof(*mp) : 2;
    const bool axis = mp && *mp == cablekit::MotionPattern::SpatialAxis;
    std::ostringstream y;
    y << "name: " << (oneIn(40) ? "Bad Name" : "r") << "\n";
    y << "motion: " << motion << "\n";
    if (oneIn(4)) y << "gravity: " << vec(3) << "\n";
    if (planar && oneIn(4)) y << "plane_tilt_deg: " << uni(-95, 96) << "\n";
    if (oneIn(3)) {
      y << "platform: {mass: " << (oneIn(20) ? num() : positiveNum())
        << ", com: " << pointText(planar);
      if (oneIn(2)) {
        y << ", inertia: [" << positiveNum() << ", " << positiveNum() << ", " << positiveNum();
        if (oneIn(3)) y << ", " << fmtDouble(uni(-100, 101) / 1000.0) << ", 0, 0";
        if (oneIn(20)) y << ", 1";
        y << "]";
      }
      y << "}\n";
    }
    const int wd = oneIn(30) ? uni(1, 7) : d;
    const bool mmdeg = oneIn(2);
    const double scale = mmdeg ? 1.0 : 1e-3;
    std::string lo = "[", hi = "[", home = "[";
    for (int i = 0; i < wd; ++i) {
      const int a = -uni(1, 301), b = uni(1, 301);
      lo += (i ? ", " : "") + fmtDouble((oneIn(40) ? -a : a) * scale);
      hi += (i ? ", " : "") + fmtDouble(b * scale);
      home += (i ? ", " : "") + fmtDouble((oneIn(40) ? 2 * b : uni(a, b + 1)) * scale);
    }
    lo += "]", hi += "]", home += "]";
    if (!oneIn(40))
      y << (mmdeg ? "workspace: {min_mm_deg: " : "workspace: {min: ") << lo
        << (mmdeg ? ", max_mm_deg: " : ", max: ") << hi << "}\n";
    if (oneIn(3)) y << (mmdeg ? "home_mm_deg: " : "home: ") << home << "\n";
    if (!oneIn(3))
      y << "defaults: {f_min: " << (oneIn(20) ? num() : "1")
        << ", f_max: " << (oneIn(20) ? num() : "100") << "}\n";
    std::vector<std::string> blocks;
    const int nb = oneIn(5) ? uni(1, 3) : 0;
    if (nb > 0) {
      y << "blocks:\n";
      for (int b = 0; b < nb; ++b) {
        const std::string bn = b == 0 ? "s" : "u";
        blocks.push_back(bn);
        if (oneIn(2)) {
          const int mn = -uni(0, 500), mx = uni(1, 500);
          y << "  - {name: " << bn << ", guide: {type: line, origin: " << pointText(planar)
            << ", direction: " << directionText(planar) << ", min_mm: " << mn << ", max_mm: " << mx
            << "}, home_mm: " << (oneIn(20) ? mx + 1 : uni(mn, mx + 1)) << "}\n";
        } else {
          y << "  - {name: " << bn << ", guide: {type: arc, centre: " << pointText(planar)
            << ", radius: " << positiveNum() << (planar ? "" : ", axis: [0, 0, 1]")
            << ", start: " << (oneIn(4) ? directionText(planar) : "[1, 0, 0]")
            << ", min_deg: " << uni(-90, 1) << ", max_deg: " << uni(1, 91)
            << "}, home_deg: " << uni(-10, 11) << "}\n";
        }
      }
    }
    const int nc = oneIn(15) ? uni(0, 15) : d + uni(0, 4);
    y << "cables:\n";
    if (nc == 0) y << "  []\n";
    for (int i = 0; i < nc; ++i) {
      const std::string cn = oneIn(40) ? "c0" : "c" + std::to_string(i);
      y << "  - {name: " << cn << ", exit: {";
      const int et = uni(0, 20);
      const bool pulley = planar ? et >= 8 && et < 19 : et == 19;
      const bool swivel = planar ? et == 19 : et >= 8;
      if (pulley) {
        y << "type: pulley, " << (oneIn(2) ? "centre: " : "centre_mm: ") << pointText(planar)
          << ", " << (oneIn(2) ? "radius: " : "radius_mm: ") << positiveNum();
        if (oneIn(3))
          y << ", axis: "
            << (oneIn(15)
                    ? std::string("[0, 1, 0]")
                    : *rc::gen::elementOf(std::vector<std::string>{"[0, 0, 1]", "[0, 0, -1]"}));
        if (oneIn(2))
          y << ", reference_deg: " << uni(-360, 361);
        else if (oneIn(3))
          y << ", reference: " << directionText(planar);
      } else if (swivel) {
        y << "type: swivel_pulley, point: " << pointText(planar)
          << ", axis: " << directionText(planar) << ", radius: " << positiveNum();
      } else {
        y << "type: eyelet, " << (oneIn(2) ? "point: " : "point_mm: ") << pointText(planar);
      }
      if (!blocks.empty() && oneIn(3))
        y << ", block: " << (oneIn(10) ? std::string("x") : *rc::gen::elementOf(blocks));
      y << "}";
      const int at = uni(0, 20);
      if (at < 12) {
        y << ", attachment: {point: "
          << (axis && !oneIn(20) ? "[0, 0, " + num() + "]" : pointText(planar)) << "}";
      } else if (at == 12 && (planar || oneIn(10))) {
        y << ", attachment: {type: circle, radius: " << positiveNum()
          << ", sense: " << *rc::gen::elementOf(std::vector<std::string>{"ccw", "cw"})
          << ", reference_deg: " << uni(-180, 181) << "}";
      }
      if (oneIn(6)) {
        const int fmin = oneIn(20) ? -1 : uni(0, 50);
        y << ", f_min: " << fmin << ", f_max: " << (oneIn(20) ? fmin : fmin + uni(1, 1000));
      }
      if (oneIn(8)) y << ", ea: " << (oneIn(20) ? num() : positiveNum());
      if (oneIn(8))
        y << ", spring: {stiffness: " << (oneIn(20) ? num() : positiveNum())
          << ", free_length_mm: " << positiveNum() << "}";
      if (oneIn(8))
        y << ", winch: {drum_radius_mm: " << positiveNum() << ", gear_ratio: " << positiveNum()
          << ", counts_per_turn: "
          << *rc::gen::weightedElement<std::string>(
                 {{8, "0"}, {8, "4096"}, {1, "2.5"}, {1, "-1"}, {1, "1e10"}})
          << "}";
      y << "}\n";
    }
    return y.str();
  });
}

// ----- (3) Mutations of real robot files -----

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

using cablekit::test::yamlFilesIn;

/// Fixtures, built-in robots and the loadable corpus files.
const std::vector<std::string>& seedTexts() {
  static const std::vector<std::string> seeds = [] {
    std::vector<std::string> s;
    for (const auto& f : yamlFilesIn(fs::path(CABLEKIT_TEST_DATA_DIR) / "robots"))
      s.push_back(readText(f));
    for (const auto& f : yamlFilesIn(CABLEKIT_ROBOTS_DIR)) s.push_back(readText(f));
    for (const auto& f : yamlFilesIn(fs::path(CABLEKIT_TEST_DATA_DIR) / "corpus"))
      if (f.filename().string().rfind("ok_", 0) == 0) s.push_back(readText(f));
    return s;
  }();
  return seeds;
}

std::vector<std::string> splitLines(const std::string& t) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start < t.size()) {
    const size_t nl = t.find('\n', start);
    const size_t end = nl == std::string::npos ? t.size() : nl + 1;
    lines.push_back(t.substr(start, end - start));
    start = end;
  }
  return lines;
}

std::string joinLines(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l;
  return s;
}

/// Spans of numbers ([-+]digits[.digits][e[-+]digits]) or of keys (identifiers followed by ':')
/// in text, by a linear scan (std::regex can take exponential time and memory on some inputs).
std::vector<std::pair<size_t, size_t>> tokenSpans(const std::string& t, bool numbers) {
  std::vector<std::pair<size_t, size_t>> spans;
  auto digit = [&](size_t i) {
    return i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]));
  };
  auto ident = [&](size_t i, bool first) {
    if (i >= t.size()) return false;
    const unsigned char c = static_cast<unsigned char>(t[i]);
    return std::isalpha(c) || c == '_' || (!first && std::isdigit(c));
  };
  for (size_t i = 0; i < t.size();) {
    if (numbers) {
      size_t j = i;
      if ((t[j] == '-' || t[j] == '+') &&
          (digit(j + 1) || (j + 2 < t.size() && t[j + 1] == '.' && digit(j + 2))))
        ++j;
      if (!digit(j) && !(t[j] == '.' && digit(j + 1))) {
        ++i;
        continue;
      }
      while (digit(j)) ++j;
      if (j < t.size() && t[j] == '.') {
        ++j;
        while (digit(j)) ++j;
      }
      if (j < t.size() && (t[j] == 'e' || t[j] == 'E')) {
        size_t k = j + 1;
        if (k < t.size() && (t[k] == '-' || t[k] == '+')) ++k;
        if (digit(k)) {
          while (digit(k)) ++k;
          j = k;
        }
      }
      spans.emplace_back(i, j - i);
      i = j;
    } else {
      if (!ident(i, true) || (i > 0 && ident(i - 1, false))) {
        ++i;
        continue;
      }
      size_t j = i;
      while (ident(j, false)) ++j;
      if (j < t.size() && t[j] == ':') spans.emplace_back(i, j - i);
      i = j;
    }
  }
  return spans;
}

/// Applies one random edit to text. Only call inside rc::gen::exec.
std::string mutate(std::string text) {
  static const std::string punct = "[]{},:-#&*!|>'\"\n\t ?%@`";
  auto lines = splitLines(text);
  const int op = uni(0, 8);
  if (lines.empty() && op != 6) return text;
  auto anyLine = [&] { return uniIndex(lines.size()); };
  switch (op) {
    case 0:
      lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(anyLine()));
      return joinLines(lines);
    case 1: {
      const size_t i = anyLine();
      lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(i), lines[i]);
      return joinLines(lines);
    }
    case 2:
    case 5: {
      const auto spans = tokenSpans(text, op == 2);
      if (spans.empty()) return text;
      const auto [pos, len] = *rc::gen::elementOf(spans);
      const std::string repl =
          op == 2
              ? *rc::gen::weightedOneOf<std::string>({{3, genNumber()},
                                                      {1, genScalar()},
                                                      {1, rc::gen::just<std::string>("[1, 2]")},
                                                      {1, rc::gen::just<std::string>("{a: 1}")}})
              : *genKey();
      return text.replace(pos, len, repl);
    }
    case 3:
      return text.substr(0, uniIndex(text.size() + 1));
    case 4: {
      const size_t i = anyLine(), j = anyLine();
      std::swap(lines[i], lines[j]);
      return joinLines(lines);
    }
    case 6: {
      const size_t pos = uniIndex(text.size() + 1);
      const char c = *rc::gen::weightedOneOf<char>(
          {{3, rc::gen::elementOf(punct)}, {1, rc::gen::arbitrary<char>()}});
      return text.insert(pos, 1, c);
    }
    default: {
      if (text.empty()) return text;
      return text.erase(uniIndex(text.size()), 1);
    }
  }
}

rc::Gen<std::string> genMutant() {
  return rc::gen::exec([] {
    const auto& seeds = seedTexts();
    std::string t = *rc::gen::elementOf(seeds);
    const int k = uni(1, 5);
    for (int i = 0; i < k; ++i) t = mutate(t);
    return t;
  });
}

// ---------------------------------------------------------------------------------------------
// Properties.

TEST(LoaderFuzz, RandomDocumentsLoadOrThrowError) {
  checkCases(1000, [] { checkLoadProperty(*genRandomDocument()); });
}

TEST(LoaderFuzz, PlausibleRobotsLoadOrThrowError) {
  checkCases(1000, [] { checkLoadProperty(*genRobot()); });
}

TEST(LoaderFuzz, MutatedRobotFilesLoadOrThrowError) {
  ASSERT_GE(seedTexts().size(), 5u) << "the fixtures in tests/robots are the mutation seeds";
  checkCases(1000, [] { checkLoadProperty(*genMutant()); });
}

TEST(LoaderFuzz, SeedsLoadUnmutated) {
  // The mutation seeds themselves are valid robots (otherwise the mutations prove little).
  for (const auto& s : seedTexts()) {
    const Outcome o = load(s);
    EXPECT_TRUE(o.model.has_value()) << o.error << o.other << "\n" << s.substr(0, 200);
  }
}

// ---------------------------------------------------------------------------------------------
// The kept corpus: tests/corpus/ok_*.yaml must load, tests/corpus/bad_*.yaml must be rejected.

TEST(LoaderCorpus, EveryFileBehavesAsItsNameSays) {
  const fs::path dir = fs::path(CABLEKIT_TEST_DATA_DIR) / "corpus";
  const auto files = yamlFilesIn(dir);
  ASSERT_FALSE(files.empty()) << "no corpus files in " << dir;
  int ok = 0, bad = 0;
  for (const auto& f : files) {
    const std::string name = f.filename().string();
    SCOPED_TRACE(name);
    const Outcome o = load(readText(f), f.string());
    EXPECT_EQ(o.other, "") << "threw something other than cablekit::Error";
    if (name.rfind("ok_", 0) == 0) {
      ++ok;
      if (!o.model) {
        ADD_FAILURE() << "expected to load, but: " << o.error;
        continue;
      }
      EXPECT_EQ(invariantViolations(*o.model), "");
    } else if (name.rfind("bad_", 0) == 0) {
      ++bad;
      EXPECT_FALSE(o.model.has_value()) << "expected to be rejected, but it loaded";
      if (!o.model && o.other.empty()) {
        EXPECT_EQ(o.error.rfind(f.string() + ":", 0), 0u)
            << "the error should start with the file name: " << o.error;
      }
    } else {
      ADD_FAILURE()
          << "corpus files are named ok_*.yaml (must load) or bad_*.yaml (must be rejected)";
    }
  }
  EXPECT_GT(ok, 0);
  EXPECT_GT(bad, 0);
}

// Each bad_*.yaml of the corpus: the line the problem is on, the key at fault and the reason, as
// read from the file (line 0: a file-level error; key "": a YAML syntax error or a key that is
// not a plain name). A new bad_*.yaml must be added here.
struct BadFile {
  const char* file;
  int line;
  const char* key;
  const char* reason;
};
const BadFile kBadFiles[] = {
    {"bad_attachment_scalar", 6, "cables[0].attachment", "expected a mapping, got 'origin'"},
    {"bad_axis_offaxis", 6, "cables[0].attachment.point", "attachments must lie on it (x = y = 0)"},
    {"bad_block_home_outside", 4, "blocks[0].home", "-0.5 is outside the guide travel [0, 1]"},
    {"bad_block_without_blocks", 6, "cables[0].exit.block", "the robot has no blocks"},
    {"bad_both_radius_units", 6, "cables[0].exit.radius_mm",
     "give either 'radius' or 'radius_mm', not both"},
    {"bad_circle_spatial", 9, "cables[3].attachment.type",
     "circle attachments need a planar motion pattern"},
    {"bad_comment_only", 0, "", "the file is empty"},
    {"bad_complex_key", 4, "", "keys must be plain names"},
    {"bad_control_chars", 2, "\\x01\\x02motion", "unknown key (did you mean 'motion'?)"},
    {"bad_counts_fraction", 4, "defaults.winch.counts_per_turn", "must be a whole number >= 0"},
    {"bad_counts_huge", 4, "defaults.winch.counts_per_turn", "must be a whole number >= 0"},
    {"bad_cyclic_alias", 5, "cables[0]", "expected a mapping"},
    {"bad_deep_maps", 1, "", "not valid YAML"},
    {"bad_deep_nesting", 1, "", "not valid YAML"},
    {"bad_document_markers_only", 0, "", "the file is empty"},
    {"bad_duplicate_cable", 8, "cables[2].name", "duplicate cable name 'a'"},
    {"bad_duplicate_key", 9, "motion", "duplicate key"},
    {"bad_empty", 0, "", "the file is empty"},
    {"bad_empty_cable_name", 6, "cables[0].name", "must not be empty"},
    {"bad_empty_values", 4, "defaults.f_max", "expected a number, got nothing (null)"},
    {"bad_exit_type_list", 6, "cables[0].exit.type",
     "expected eyelet, pulley or swivel_pulley, got a list"},
    {"bad_fmin_equals_fmax", 4, "defaults.f_max", "must exceed f_min = 100, got 100"},
    {"bad_fuzz_axis_offaxis_binary_description", 9, "cables[1].attachment.point_mm",
     "attachments must lie on it"},
    {"bad_fuzz_lone_colon", 1, "", "keys must be plain names"},
    {"bad_fuzz_nested_flow_maps", 1, "", "not valid YAML"},
    {"bad_fuzz_null_guide_type", 10, "blocks[1].guide.type",
     "expected line or arc, got nothing (null)"},
    {"bad_fuzz_tag_as_type", 6, "cables[0].exit.type", "expected eyelet, pulley or swivel_pulley"},
    {"bad_fuzz_typo_type_key", 7, "cables[1].exit.tyxe", "unknown key (did you mean 'type'?)"},
    {"bad_gear_zero", 4, "defaults.winch.gear_ratio", "must be > 0"},
    {"bad_hex_number", 4, "defaults.f_max", "expected a number, got '0x64'"},
    {"bad_home_deg_on_line_guide", 4, "blocks[0].home_deg",
     "a line guide's coordinate is a length"},
    {"bad_home_outside_workspace", 4, "home",
     "y = 0.101 lies outside the workspace box [-0.1, 0.1]"},
    {"bad_huge_number", 4, "defaults.f_max", "out of the range of a double"},
    {"bad_inertia_four", 4, "platform.inertia", "expected 3 or 6 numbers"},
    {"bad_inertia_indefinite", 4, "platform.inertia", "must be positive semi-definite"},
    {"bad_inf", 4, "defaults.f_max", "expected a finite number, got '.inf'"},
    {"bad_invalid_utf8", 1, "name", "must be non-empty and use only a-z, 0-9"},
    {"bad_list_top", 1, "<top>", "expected a mapping, got a list"},
    {"bad_long_key", 4, "", "not valid YAML"},
    {"bad_merge_key", 4, "base", "unknown key"},
    {"bad_name_uppercase", 1, "name", "use only a-z, 0-9"},
    {"bad_nan", 6, "cables[0].exit.point[0]", "expected a finite number, got '.nan'"},
    {"bad_near_miss_nested", 6, "cables[0].exit.pont", "unknown key (did you mean 'point'?)"},
    {"bad_negative_mass", 4, "platform.mass", "must be >= 0"},
    {"bad_negative_radius", 6, "cables[0].exit.radius_mm", "must be > 0, got -0.02"},
    {"bad_nul_byte", 4, "defaults.f_max", "expected a number, got '1\\x00"},
    {"bad_null_key", 4, "", "keys must be plain names"},
    {"bad_null_values", 1, "name", "expected text, got nothing (null)"},
    {"bad_planar_z", 6, "cables[0].exit.point", "planar robots need z = 0"},
    {"bad_pulley_spatial", 6, "cables[0].exit.type",
     "a fixed-plane pulley cannot follow a spatial platform"},
    {"bad_reference_parallel", 6, "cables[0].exit.reference",
     "must not be parallel to the pulley axis"},
    {"bad_scalar_top", 1, "<top>", "expected a mapping, got 'planar_point'"},
    {"bad_second_document", 9, "", "a second YAML document starts here"},
    {"bad_self_alias_map", 3, "workspace.min", "expected a list of numbers, got a mapping"},
    {"bad_swivel_planar", 6, "cables[0].exit.type", "swivel pulleys are for spatial robots"},
    {"bad_syntax_map_value", 2, "", "not valid YAML"},
    {"bad_syntax_unclosed", 6, "", "not valid YAML"},
    {"bad_tab_indent", 7, "", "not valid YAML"},
    {"bad_tagged_binary", 4, "defaults.f_max", "expected a number"},
    {"bad_thirteen_cables", 6, "cables", "13 cables given, at most 12"},
    {"bad_tilt_91", 4, "plane_tilt_deg", "must be within [-90, 90] degrees"},
    {"bad_tiny_axis", 6, "cables[0].exit.axis", "must be a non-zero vector"},
    {"bad_too_few_cables", 6, "cables", "2 cables cannot control the 3 DOF"},
    {"bad_two_robots", 9, "", "a second YAML document starts here"},
    {"bad_unknown_anchor", 4, "", "not valid YAML: the referenced anchor is not defined"},
    {"bad_unknown_block", 7, "cables[0].exit.block", "no block 'slidr' (did you mean 'slider'?)"},
    {"bad_unknown_key", 3, "workspce", "unknown key (did you mean 'workspace'?)"},
    {"bad_unknown_motion", 2, "motion",
     "unknown motion pattern 'planar_pint' (did you mean 'planar_point'?)"},
    {"bad_workspace_inverted", 3, "workspace", "min x must be below max"},
    {"bad_workspace_wrong_length", 3, "workspace.max", "has 2 coordinates (x, y), got 3"},
    {"bad_zero_axis", 6, "cables[0].exit.axis", "must be a non-zero vector"},
    {"bad_zero_cables", 5, "cables", "needs at least one cable"}};

TEST(LoaderCorpus, EveryBadFileNamesItsLineKeyAndReason) {
  const fs::path dir = fs::path(CABLEKIT_TEST_DATA_DIR) / "corpus";
  std::set<std::string> listed;
  for (const BadFile& b : kBadFiles) {
    listed.insert(std::string(b.file) + ".yaml");
    const fs::path f = dir / (std::string(b.file) + ".yaml");
    SCOPED_TRACE(f.filename().string());
    const Outcome o = load(readText(f), f.filename().string());
    ASSERT_FALSE(o.model.has_value()) << "loaded";
    ASSERT_EQ(o.other, "");
    const std::string where =
        f.filename().string() + ":" + (b.line > 0 ? std::to_string(b.line) + ":" : "");
    EXPECT_EQ(o.error.rfind(where, 0), 0u) << "expected '" << where << "': " << o.error;
    if (b.line > 0) {  // a column follows the line
      const size_t c = where.size();
      EXPECT_TRUE(c < o.error.size() && std::isdigit(static_cast<unsigned char>(o.error[c])))
          << o.error;
    }
    if (std::string(b.key).empty()) {
      EXPECT_EQ(o.error.find(": key '"), o.error.find(": key '':")) << o.error;
    } else {
      EXPECT_NE(o.error.find("key '" + std::string(b.key) + "':"), std::string::npos) << o.error;
    }
    EXPECT_NE(o.error.find(b.reason), std::string::npos)
        << "reason '" << b.reason << "': " << o.error;
  }
  for (const auto& f : yamlFilesIn(dir)) {
    const std::string name = f.filename().string();
    // bad_device_*.yaml have their own table (tests/test_device_description.cpp).
    if (name.rfind("bad_", 0) == 0 && name.rfind("bad_device_", 0) != 0) {
      EXPECT_TRUE(listed.count(name)) << name << " is not in kBadFiles";
    }
  }
}

}  // namespace
