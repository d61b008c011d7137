// The properties of the fuzz targets (tests/fuzz/targets.hpp).
#include "targets.hpp"

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "cablekit/cablekit.hpp"
#include "common.hpp"
#include "format.hpp"

namespace cablekit::fuzz {

namespace {

/// Prints what was violated and traps.
[[noreturn]] void violated(const char* what) {
  std::fprintf(stderr, "fuzz property violated: %s\n", what);
  __builtin_trap();
}

/// A reader's error must start with the origin ("fuzz.yaml:3:1: ...").
void checkOrigin(const Error& e, const std::string& origin) {
  if (std::string(e.what()).rfind(origin + ":", 0) != 0)
    violated("the error message does not start with the origin");
}

/// A loaded trajectory: at least two knots, finite and strictly increasing times, finite knot
/// states of the trajectory's size.
void checkTrajectory(const Trajectory& t) {
  if (t.size() < 2) violated("fewer than two knots");
  const auto& ts = t.times();
  for (size_t k = 0; k < ts.size(); ++k) {
    if (!std::isfinite(ts[k])) violated("a knot time is not finite");
    if (k > 0 && !(ts[k] > ts[k - 1])) violated("knot times do not increase");
  }
  if (t.poses().rows() != t.dof() || t.poses().cols() != t.size()) violated("pose matrix size");
  if (!t.poses().allFinite() || !t.velocities().allFinite() || !t.accelerations().allFinite())
    violated("non-finite knot states");
}

bool isUnit(const Vec3& v) {
  return v.allFinite() && std::abs(v.norm() - 1.0) < 1e-12;
}

void checkModel(const RobotModel& m) {
  if (m.numCables() < m.dof() || m.numCables() > kMaxCables)
    violated("cable count outside [dof, 12]");
  if (m.home().size() != m.dof() || m.workspaceMin().size() != m.dof() ||
      m.workspaceMax().size() != m.dof())
    violated("pose size differs from the DOF");
  for (int k = 0; k < m.dof(); ++k) {
    if (!(m.workspaceMin()[k] < m.workspaceMax()[k])) violated("workspace min >= max");
    if (!(m.home()[k] >= m.workspaceMin()[k] && m.home()[k] <= m.workspaceMax()[k]))
      violated("home outside workspace");
  }
  for (const auto& b : m.blocks()) {
    if (!isUnit(b.guide.direction)) violated("guide direction not unit");
    if (b.guide.type == Guide::Type::Arc && !isUnit(b.guide.axis)) violated("arc axis not unit");
    if (!(b.home >= b.guide.min && b.home <= b.guide.max)) violated("block home outside its guide");
  }
  for (const auto& c : m.cables()) {
    if (!(std::isfinite(c.f_min) && std::isfinite(c.f_max) && c.f_min >= 0 && c.f_min < c.f_max))
      violated("tension limits");
    if (!c.exit.point.allFinite() || !c.attachment.point.allFinite())
      violated("non-finite geometry");
    if (c.exit.block < -1 || c.exit.block >= m.numBlocks()) violated("block index");
    if (c.exit.type != FrameExit::Type::Eyelet) {
      if (!(c.exit.radius > 0 && std::isfinite(c.exit.radius))) violated("pulley radius");
      if (!isUnit(c.exit.axis)) violated("pulley axis not unit");
    }
    if (c.exit.type == FrameExit::Type::Pulley &&
        (!isUnit(c.exit.reference) || std::abs(c.exit.reference.dot(c.exit.axis)) > 1e-9))
      violated("pulley reference");
  }
}

const std::vector<RobotModel>& robots() {
  static const std::vector<RobotModel> r = [] {
    std::vector<RobotModel> v;
    for (const auto& n : builtinRobotNames()) v.push_back(loadRobot(n));
    return v;
  }();
  return r;
}

void checkNamed(const Error& e, const std::string& option) {
  if (std::string(e.what()).find(option) == std::string::npos)
    violated("the error does not name the option");
}

}  // namespace

void robotInput(const std::string& text) {
  try {
    checkModel(loadRobotFromString(text, "fuzz.yaml"));
  } catch (const Error& e) {
    checkOrigin(e, "fuzz.yaml");
  }
}

void exerciseInput(const std::string& text) {
  try {
    checkTrajectory(loadTrajectoryYaml(text, "fuzz.yaml"));
  } catch (const Error& e) {
    checkOrigin(e, "fuzz.yaml");
  }
}

void csvInput(const std::string& text) {
  try {
    checkTrajectory(loadTrajectoryCsv(text, "fuzz.csv"));
  } catch (const Error& e) {
    checkOrigin(e, "fuzz.csv");
  }
}

void familyInput(const std::string& text) {
  try {
    const DesignFamily f = loadDesignFamilyFromString(text, "fuzz.yaml");
    const Eigen::VectorXd lo = f.lowerBounds(), hi = f.upperBounds();
    if (lo.size() != hi.size()) violated("bound sizes differ");
    for (Eigen::Index k = 0; k < lo.size(); ++k)
      if (!(std::isfinite(lo[k]) && std::isfinite(hi[k]) && lo[k] <= hi[k]))
        violated("parameter bounds not finite and ordered");
  } catch (const Error& e) {
    checkOrigin(e, "fuzz.yaml");
  }
}

void numbersInput(const std::string& input) {
  if (input.empty()) return;
  const int pick = static_cast<unsigned char>(input[0]);
  const std::string text = input.substr(1);
  const auto& rs = robots();
  const RobotModel& r = rs[static_cast<size_t>(pick >> 4) % rs.size()];
  const bool mmDeg = (pick & 8) != 0;
  using namespace cli;
  try {
    switch (pick & 7) {
      case 0:
        for (double v : parseList(text, "--list"))
          if (!std::isfinite(v)) violated("parseList returned a non-finite number");
        break;
      case 1: {
        const Pose p = readPose(r, text, mmDeg, "--pose");
        if (p.size() != r.dof() || !p.allFinite()) violated("readPose");
        break;
      }
      case 2: {
        const BlockVector b = readBlocks(r, text);
        if (b.size() != r.numBlocks() || !b.allFinite()) violated("readBlocks");
        break;
      }
      case 3: {
        const Wrench w = readWrench(r, text, "--wrench");
        if (w.size() != r.dof() || !w.allFinite()) violated("readWrench");
        break;
      }
      case 4: {
        const Sweep s = readSweep(r, text, mmDeg, "worst");
        if (!(std::isfinite(s.lo[0]) && std::isfinite(s.hi[0]) && s.points[0] >= 1))
          violated("readSweep");
        break;
      }
      case 5: {
        int v = 0;
        (void)CLI::detail::lexical_cast(text, v);
        break;
      }
      default: {
        double v = 0;
        (void)CLI::detail::lexical_cast(text, v);
        break;
      }
    }
  } catch (const Error& e) {
    const int k = pick & 7;
    checkNamed(e, k == 0   ? "--list"
                  : k == 1 ? "--pose"
                  : k == 2 ? "--blocks"
                  : k == 3 ? "--wrench"
                           : "--sweep");
  }
}

void consoleInput(const std::string& input) {
  if (input.empty()) return;
  const std::string body = input.substr(1);
  const ConsoleRole role = (input[0] & 0x10) ? ConsoleRole::Patient : ConsoleRole::Therapist;
  try {
    switch (static_cast<unsigned char>(input[0]) % 5) {
      case 0: {
        const ConsoleCommand c = parseConsoleCommand(body, role);
        if (c.cmd != "exercise" && (!parseHostEvent(c.cmd) || *parseHostEvent(c.cmd) != c.event))
          violated("a command whose name is not the event it carries");
        if (role == ConsoleRole::Patient && c.event != DeviceEvent::Stop &&
            c.event != DeviceEvent::EmergencyStop)
          violated("the patient view sent more than stop or estop");
        break;
      }
      case 1:
        if (parsePatientRequest(body).empty()) violated("an empty patient name");
        break;
      case 2: {
        const Prescription p = parsePrescriptionRequest(body);
        if (p.patient <= 0 || p.exercise.empty() || p.controller.empty() ||
            !(p.assist_level >= 0 && p.assist_level <= 1) || p.repetitions < 1 ||
            p.repetitions > 1000 || !(p.duration >= 0) || !(p.sample_rate > 0))
          violated("a prescription outside its documented ranges");
        break;
      }
      case 3:
        if (parseSessionRequest(body) <= 0) violated("a prescription id <= 0");
        break;
      default:
        if (parseId(body, "session") <= 0) violated("an id <= 0");
        break;
    }
  } catch (const ApiError& e) {
    if (e.status() != 400 && e.status() != 403) violated("a request error that is not 400 or 403");
    if (std::string(e.what()).empty()) violated("a request error without a message");
  }
}

}  // namespace cablekit::fuzz
