// cablekit workspace, compare (thesis 2.5, Table 2.1).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include <unistd.h>
#include <fstream>
#include <map>
#include "cablekit/cablekit.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "format.hpp"
#include "plot.hpp"

namespace cablekit::cli {
namespace {

using nlohmann::json;

/// Thesis Table 2.1 (theta_e = 0): max, min, mean, sd of each index for the three planar CRPMs.
const std::map<std::string, std::map<std::string, std::array<double, 4>>>& thesisTable21() {
  static const std::map<std::string, std::map<std::string, std::array<double, 4>>> t = {
      {"feriba3",
       {{"iF", {1.00, 0.65, 0.78, 0.08}},
        {"iM", {1.00, 0.62, 0.77, 0.09}},
        {"iI", {0.65, 0.59, 0.62, 0.01}},
        {"P", {2.42, 1.00, 1.74, 0.36}},
        {"dexterity", {1.00, 0.79, 0.85, 0.05}},
        {"inertial", {1.00, 0.69, 0.78, 0.07}}}},
      {"cddr",
       {{"iF", {0.96, 0.50, 0.73, 0.10}},
        {"iM", {0.99, 0.47, 0.70, 0.12}},
        {"iI", {0.64, 0.56, 0.60, 0.02}},
        {"P", {3.97, 1.00, 1.95, 0.65}},
        {"dexterity", {0.75, 0.70, 0.73, 0.02}},
        {"inertial", {0.68, 0.60, 0.65, 0.02}}}},
      {"cdhd",
       {{"iF", {0.94, 0.34, 0.68, 0.14}},
        {"iM", {0.81, 0.28, 0.53, 0.12}},
        {"iI", {0.67, 0.54, 0.60, 0.03}},
        {"P", {7.55, 1.00, 2.46, 1.26}},
        {"dexterity", {0.84, 0.58, 0.67, 0.06}},
        {"inertial", {0.78, 0.45, 0.57, 0.07}}}},
  };
  return t;
}

int cmdCompare(const std::vector<std::string>& robots, int points, bool asJson) {
  if (robots.empty())
    throw Error("compare: give one or more robots, e.g. cablekit compare feriba3 cddr cdhd");
  if (points < 11 || points > 2001)
    throw Error(fmt::format("--points: {} is outside [11, 2001]", points));
  const std::vector<std::string> keys = {"iF", "iM", "iI", "P", "dexterity", "inertial"};
  json out = {{"robots", json::object()}};
  for (const std::string& name : robots) {
    const RobotModel r = loadRobot(name);
    if (r.motion() != MotionPattern::PlanarRigid)
      throw Error(
          fmt::format("compare: robot '{}' is {}; the comparison of thesis 2.5 is for planar rigid "
                      "(1R2T) robots",
                      r.name(), fileName(r.motion())));
    // The layout's side l (extent of the exits), the reference circle of radius l/4 about their
    // centre, the attachment radius r of the normalisation iM,max = 2 r f_max (thesis 2.5.4.1).
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    double ra = 0;
    for (const Cable& c : r.cables()) {
      lo = lo.cwiseMin(c.exit.point.head<2>()), hi = hi.cwiseMax(c.exit.point.head<2>());
      ra = std::max(ra, c.attachment.type == Attachment::Type::Circle ? c.attachment.radius
                                                                      : c.attachment.point.norm());
    }
    const double side = (hi - lo).maxCoeff();
    const Eigen::Vector2d centre = 0.5 * (lo + hi);
    const double fmax = r.cable(0).f_max;
    KinematicsData home(r);
    Pose x0 = r.home();
    x0[0] = centre.x(), x0[1] = centre.y();
    if (inverseKinematics(r, x0, home) != KinematicsStatus::Ok)
      throw Error(fmt::format("compare: robot '{}': no kinematics at the layout centre", r.name()));
    GridSpec g;
    g.lo = {centre.x() - side / 2, centre.y() - side / 2, 0};
    g.hi = {centre.x() + side / 2, centre.y() + side / 2, 0};
    g.points = {points, points, 1};
    g.base = x0;
    // L_A is the design constant (2.26): (2.16) at an isotropic pose of the layout when there is
    // one (Feriba-3: the centre; CDHD: (0, +-122.5) mm, found on a coarse grid), else at the
    // centre (the CDDR, which is nowhere isotropic).
    GridSpec coarse = g;  // the layout's square less a 10 % band along its edges
    coarse.lo = {centre.x() - 0.4 * side, centre.y() - 0.4 * side, 0};
    coarse.hi = {centre.x() + 0.4 * side, centre.y() + 0.4 * side, 0};
    coarse.points = {101, 101, 1};
    const GridResult local = evaluateGrid(
        r, coarse, {"dexterity", "L"},
        [](const RobotModel& m, const Pose&, const KinematicsData& k, double* o) {
          double v = 0;
          o[0] = dexterity(m, k, DexterityOptions{}, v) == IndexStatus::Ok ? v : std::nan("");
          o[1] = characteristicLength(m, k);
        });
    double best = -1, LA = characteristicLength(r, home);
    for (int i = 0; i < coarse.size(); ++i)
      if (std::isfinite(local.at(i, 0)) && local.at(i, 0) > best + 1e-12)
        best = local.at(i, 0), LA = local.at(i, 1);
    const double LL = inertialCharacteristicLength(r, LA);  // (2.25)
    const double R = side / 4;
    const GridResult res = evaluateGrid(
        r, g, keys, [&](const RobotModel& m, const Pose& x, const KinematicsData& k, double* o) {
          for (int c = 0; c < 6; ++c) o[c] = std::nan("");
          if (std::hypot(x[0] - centre.x(), x[1] - centre.y()) > R * (1 + 1e-12)) return;
          thread_local WrenchSetWorkspace ws;
          const CableVector flo =
              CableVector::Zero(m.numCables());  // footnote 1 of 2.1: f_min neglected
          CableVector fhi(m.numCables());
          for (int i = 0; i < m.numCables(); ++i) fhi[i] = m.cable(i).f_max;
          ManipulabilityIndices mi;
          if (availableWrenchSet(k.A, flo, fhi, ws) == WrenchSetStatus::Ok &&
              manipulabilityIndices(ws, forceDimensions(m.motion()), mi) == WrenchSetStatus::Ok) {
            const ManipulabilityMaxima mx = planarCrpmIndexMaxima(fmax, ra);
            o[0] = mi.force / mx.force, o[1] = mi.moment / mx.moment, o[2] = mi.coupling;
          }
          PowerOptions po;
          po.bound_ratio = 10;  // Table 2.1: f_max = 10 f_min
          PowerDissipation pd;
          if (powerDissipation(m, k, po, pd) == PowerStatus::Ok) o[3] = pd.ratio;
          double v = 0;
          if (dexterity(m, k, DexterityOptions{LA}, v) == IndexStatus::Ok) o[4] = v;
          if (inertialIsotropy(m, k, InertiaOptions{LL}, v) == IndexStatus::Ok) o[5] = v;
        });
    json rj = json::object();
    const auto& thesis = thesisTable21();
    const auto t = thesis.find(r.name());
    for (int c = 0; c < 6; ++c) {
      const RegionStatistics st = statistics(res, c);
      rj[keys[static_cast<size_t>(c)]] = {
          {"max", st.max}, {"min", st.min}, {"mean", st.mean}, {"sd", st.sd}, {"points", st.count}};
    }
    out["robots"][r.name()] = rj;
    if (t != thesis.end()) out["thesis"][r.name()] = t->second;
    out["settings"][r.name()] = {{"side", side}, {"reference_radius", R}, {"attachment_radius", ra},
                                 {"L_A", LA},    {"L_Lambda", LL},        {"grid_points", points}};
  }
  if (asJson) {
    printJson(out);
    return 0;
  }
  fmt::print(
      "thesis 2.5 comparison at theta = 0 over the reference circle of radius l/4 ({} x {} grid)\n",
      points, points);
  fmt::print("{:<10} {:<10} {:>31}   {:>27}\n", "robot", "index", "cablekit max / min / mean / sd",
             "thesis Table 2.1");
  for (const auto& [name, rj] : out["robots"].items()) {
    for (const std::string& k : keys) {
      const auto& v = rj[k];
      std::string th = "-";
      if (out.contains("thesis") && out["thesis"].contains(name)) {
        const auto a = out["thesis"][name][k];
        th = fmt::format("{:.2f} / {:.2f} / {:.2f} / {:.2f}", a[0].get<double>(),
                         a[1].get<double>(), a[2].get<double>(), a[3].get<double>());
      }
      fmt::print("{:<10} {:<10} {:>7.3f} / {:>5.3f} / {:>5.3f} / {:>5.3f}   {:>27}\n", name, k,
                 v["max"].get<double>(), v["min"].get<double>(), v["mean"].get<double>(),
                 v["sd"].get<double>(), th);
    }
  }
  return 0;
}

/// Index functions available to `cablekit workspace`.
struct IndexFunction {
  const char* name;
  const char* label;
  PoseFunction f;
};

std::vector<IndexFunction> workspaceIndices() {
  return {
      {"closure", "wrench closure (1 = yes)",
       [](const RobotModel&, const Pose&, const KinematicsData& k, double* o) {
         o[0] = wrenchClosure(k.A).closed() ? 1.0 : std::nan("");
       }},
      {"condition", "1/cond(A) of the structure matrix",
       [](const RobotModel&, const Pose&, const KinematicsData& k, double* o) {
         Eigen::JacobiSVD<StructureMatrix> svd(k.A);
         const auto sv = svd.singularValues();
         o[0] = sv[0] > 0 ? sv[sv.size() - 1] / sv[0] : 0.0;
       }},
      {"dexterity", "dexterity 1/cond(A_bar) (thesis 2.13-2.16)",
       [](const RobotModel& m, const Pose&, const KinematicsData& k, double* o) {
         double v;
         o[0] = dexterity(m, k, DexterityOptions{}, v) == IndexStatus::Ok ? v : std::nan("");
       }},
      {"inertial", "inertial isotropy 1/cond(Lambda_bar) (thesis 2.20-2.25)",
       [](const RobotModel& m, const Pose&, const KinematicsData& k, double* o) {
         double v;
         o[0] = inertialIsotropy(m, k, InertiaOptions{}, v) == IndexStatus::Ok ? v : std::nan("");
       }},
      {"power", "power dissipation P/P_min (thesis 2.4-2.7)",
       [](const RobotModel& m, const Pose&, const KinematicsData& k, double* o) {
         PowerDissipation p;
         o[0] =
             powerDissipation(m, k, PowerOptions{}, p) == PowerStatus::Ok ? p.ratio : std::nan("");
       }},
      {"iF", "isotropic force iF [N] (thesis 2.3, 0 <= f <= f_max)",
       [](const RobotModel& m, const Pose&, const KinematicsData& k, double* o) {
         thread_local WrenchSetWorkspace ws;
         const CableVector lo = CableVector::Zero(m.numCables());
         CableVector hi(m.numCables());
         for (int i = 0; i < m.numCables(); ++i) hi[i] = m.cable(i).f_max;
         ManipulabilityIndices mi;
         o[0] = availableWrenchSet(k.A, lo, hi, ws) == WrenchSetStatus::Ok &&
                        manipulabilityIndices(ws, forceDimensions(m.motion()), mi) ==
                            WrenchSetStatus::Ok
                    ? mi.force
                    : std::nan("");
       }},
      {"stiffness", "stiffness ratio lambda_min/lambda_max of K (Ennaiem 12)",
       [](const RobotModel& m, const Pose&, const KinematicsData& k, double* o) {
         double v;
         o[0] = stiffnessRatio(m, k, StiffnessOptions{}, v) == IndexStatus::Ok ? v : std::nan("");
       }},
  };
}

int cmdWorkspace(const std::string& robot, const std::string& index, const std::string& rect,
                 const std::string& circle, int points, const std::string& baseText, bool mmDeg,
                 const std::string& out, bool asJson) {
  const RobotModel r = loadRobot(robot);
  const auto all = workspaceIndices();
  const IndexFunction* fn = nullptr;
  std::vector<std::string> known;
  for (const auto& f : all) {
    known.push_back(f.name);
    if (index == f.name) fn = &f;
  }
  if (!fn)
    throw Error(
        fmt::format("--index: unknown index '{}'; available: {}", index, fmt::join(known, ", ")));
  if (points < 2 || points > 2001)
    throw Error(fmt::format("--points: {} is outside [2, 2001]", points));
  GridSpec g;
  g.points = {points, points, 1};
  if (!baseText.empty()) g.base = readPose(r, baseText, mmDeg, "--base");
  const double f = mmDeg ? 1e-3 : 1.0;
  if (!circle.empty()) {
    const auto v = parseList(circle, "--circle");
    if (v.size() != 3) throw Error("--circle: expected cx,cy,radius");
    g.shape = RegionShape::Circle;
    g.centre = {v[0] * f, v[1] * f};
    g.radius = v[2] * f;
  } else {
    std::vector<double> v;
    if (rect.empty()) {
      v = {r.workspaceMin()[0], r.workspaceMax()[0], r.workspaceMin()[1], r.workspaceMax()[1]};
    } else {
      v = parseList(rect, "--rect");
      if (v.size() != 4) throw Error("--rect: expected xmin,xmax,ymin,ymax");
      for (double& a : v) a *= f;
    }
    g.lo = {v[0], v[2], 0};
    g.hi = {v[1], v[3], 0};
  }
  if (const std::string e = g.validate(r); !e.empty()) throw Error("workspace: " + e);
  const bool tty = !asJson && isatty(fileno(stderr));
  GridOptions opts;
  if (tty) opts.progress = [](double d) { std::fprintf(stderr, "\rworkspace: %3.0f %%", 100 * d); };
  const GridResult res = evaluateGrid(r, g, {fn->name}, fn->f, opts);
  if (tty) std::fprintf(stderr, "\n");
  const RegionStatistics st = statistics(res);
  int inside = 0;
  for (int i = 0; i < g.size(); ++i) inside += g.inside(i);
  json j = {{"robot", r.name()},
            {"index", fn->name},
            {"points", inside},
            {"defined", st.count},
            {"statistics", {{"max", st.max}, {"min", st.min}, {"mean", st.mean}, {"sd", st.sd}}}};
  if (!out.empty()) {
    {
      std::ofstream csv(out + ".csv");
      if (!csv) throw Error("--out: cannot write " + out + ".csv");
      writeCsv(r, res, csv);
    }
    MapOptions mo;
    mo.title = fmt::format("{}: {}", r.name(), fn->label);
    mo.label = fn->label;
    if (g.shape == RegionShape::Circle)
      mo.reference_radius = g.radius, mo.reference_centre = g.centre;
    contourMap(r, res, 0, out, mo);
    j["files"] = {out + ".csv", out + ".png", out + ".svg"};
  }
  if (asJson) {
    printJson(j);
    return 0;
  }
  fmt::print("robot {}: {} over {} grid points ({} defined)\n", r.name(), fn->label, inside,
             st.count);
  fmt::print("max {}  min {}  mean {}  sd {}\n", num(st.max), num(st.min), num(st.mean),
             num(st.sd));
  if (!out.empty()) fmt::print("wrote {0}.csv, {0}.png, {0}.svg\n", out);
  return 0;
}

}  // namespace

}  // namespace cablekit::cli

namespace cablekit::cli {

void addWorkspaceCommands(CLI::App& app, int& rc) {
  struct Args : RobotArgs {
    std::string index = "closure", rect, circle, base, out;
    int points = 101;
    std::vector<std::string> compared;
    int compare_points = 500;
  };
  auto a = std::make_shared<Args>();
  auto* workspace =
      app.add_subcommand("workspace", "evaluate an index over a grid of poses, with maps");
  addRobotArgs(workspace, *a);
  workspace->add_option(
      "--index", a->index,
      "closure, condition, dexterity, inertial, power, iF or stiffness (default closure)");
  workspace->add_option("--rect", a->rect,
                        "xmin,xmax,ymin,ymax (default: the robot's workspace box)");
  workspace->add_option("--circle", a->circle, "cx,cy,radius instead of a rectangle");
  workspace->add_option("--points", a->points, "samples per axis (default 101)");
  workspace->add_option("--base", a->base, "values of the other pose coordinates (default: home)");
  workspace->add_option("--out", a->out, "write OUT.csv, OUT.png and OUT.svg");
  workspace->callback([a, &rc] {
    rc = cmdWorkspace(a->robot, a->index, a->rect, a->circle, a->points, a->base, a->mm_deg, a->out,
                      a->json);
  });
  auto* compare =
      app.add_subcommand("compare", "the indices of thesis 2.5 (Table 2.1) for planar robots");
  compare->add_option("ROBOTS", a->compared, "robots to compare (built-in names or .yaml paths)")
      ->required();
  compare->add_flag("--json", a->json, "print one JSON document");
  compare->add_option("--points", a->compare_points,
                      "grid points per side of the layout's square (default 500)");
  compare->callback([a, &rc] { rc = cmdCompare(a->compared, a->compare_points, a->json); });
}

}  // namespace cablekit::cli
