// cablekit design adaptive: the adaptive-design theory of thesis ch. 3 (docs/adaptive-design.md).
// cablekit design task: task-based design optimisation, Ennaiem et al. (docs/task-design.md).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "cablekit/design/adaptive.hpp"
#include "cablekit/design/family.hpp"
#include "cablekit/design/optimize.hpp"
#include "cablekit/design/task.hpp"
#include "cablekit/error.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/model/write.hpp"
#include "cablekit/trajectory/exercises.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "format.hpp"
#include "mpi.hpp"
#include "plot.hpp"
#include "progress.hpp"

namespace cablekit::cli {
namespace {

using nlohmann::json;

/// Options of `design adaptive`.
struct AdaptiveArgs {
  double r_req = 0.3;           // m, thesis 3.2.4
  double f_req = 50;            // N, thesis 3.2.4
  double k_traditional = 0.25;  // thesis 3.2.4
  double k_semi = 0.4645;       // thesis 3.2.3 / Fig. 3.6(b) (3.2.4 prints 0.5, see the docs)
  double f_max = 0;             // N, > 0 overrides both k
  double kappa = 0.8;           // kappa_REQ^-1 of the 3-DOF example (thesis 3.3.3)
  int samples = 101;            // points of each design-diagram curve
  int points = 201;             // grid points per side of the Fig. 3.6(b) maps
  std::string out;
  bool json = false;
};

/// The numbers thesis 3.2.4 prints for its example (r_REQ = 300 mm, F_REQ = 50 N).
json thesisExample(AdaptiveDesignType t) {
  switch (t) {
    case AdaptiveDesignType::Traditional:
      return {{"k", 0.25}, {"R_mm", 741}, {"f_max", 231}};
    case AdaptiveDesignType::Triangular:
      return {{"R_mm", 424}, {"f_max", 58}};
    case AdaptiveDesignType::Circular:
      return {{"R_mm", 300}, {"f_max", 58}};
    case AdaptiveDesignType::SemiAdaptive:
      return {{"k", 0.5}, {"L_mm", 506}, {"H_mm", 353}, {"f_max", 124}};
  }
  return json::object();
}

json designJson(const AdaptiveDesign& d) {
  json j = {{"type", toString(d.type)},
            {"k", d.k},
            {"f_max", d.f_max},
            {"i_f_max", d.i_f_max},
            {"size_ratio", d.size_ratio},
            {"area_total", d.area_total},
            {"area_ratio", d.area_ratio},
            {"guides", d.guides},
            {"guide_length", d.guide_length}};
  if (d.type == AdaptiveDesignType::SemiAdaptive) {
    j["L"] = d.L;
    j["H"] = d.H;
    j["chi_req"] = d.chi_req;
  } else {
    j["R"] = d.R;
  }
  return j;
}

/// Writes rows of numbers as CSV with a header.
void writeTable(const std::string& path, const std::vector<std::string>& header,
                const std::vector<std::vector<double>>& rows) {
  std::ofstream f(path);
  if (!f) throw Error("--out: cannot write " + path);
  f << fmt::format("{}\n", fmt::join(header, ","));
  for (const auto& r : rows) {
    for (size_t i = 0; i < r.size(); ++i) f << (i ? "," : "") << fmt::format("{:.12g}", r[i]);
    f << '\n';
  }
}

/// The i_F/i_F,max map of a design over its theoretical workspace (Figs 3.2b, 3.6b): CSV and map.
void writeForceMap(const AdaptiveDesign& d, const std::string& stem, const std::string& title,
                   int points) {
  const RobotModel m = adaptiveDesignModel(d);
  const std::vector<Vec2> hull = theoreticalWorkspace(m);
  GridSpec g;
  g.lo = {1e300, 1e300, 0};
  g.hi = {-1e300, -1e300, 0};
  for (const Vec2& p : hull)
    for (size_t a = 0; a < 2; ++a)
      g.lo[a] = std::min(g.lo[a], p[static_cast<Eigen::Index>(a)]),
      g.hi[a] = std::max(g.hi[a], p[static_cast<Eigen::Index>(a)]);
  g.points = {points, points, 1};
  GridResult res = adaptiveForceGrid(d, m, g);
  // Blank outside the theoretical workspace (the convex hull of the exits' travel).
  for (int i = 0; i < g.size(); ++i) {
    const Pose x = g.pose(m, i);
    if (!insideConvexPolygon(hull, Vec2(x[0], x[1])))
      for (int c = 0; c < res.channels; ++c)
        res.values[static_cast<size_t>(i * res.channels + c)] = std::nan("");
  }
  {
    std::ofstream csv(stem + ".csv");
    if (!csv) throw Error("--out: cannot write " + stem + ".csv");
    writeCsv(m, res, csv);
  }
  MapOptions mo;
  mo.title = title;
  mo.label = "iF / iF,max";
  mo.contours = 10;
  mo.reference_radius = d.r_req;
  contourMap(m, res, 1, stem, mo);
}

/// Writes the figures into `dir`; returns the files written.
std::vector<std::string> writeFigures(const AdaptiveArgs& a, const AdaptiveRequirement& semi_req,
                                      const AdaptiveRequirement& trad_req) {
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) throw Error(fmt::format("--out: cannot create directory {}: {}", a.out, ec.message()));
  const std::string dir = (std::filesystem::path(a.out) / "").string();
  std::vector<std::string> files;
  auto add = [&](const std::string& stem, bool plot) {
    files.push_back(stem + ".csv");
    if (plot) files.push_back(stem + ".png"), files.push_back(stem + ".svg");
  };

  // Figs 3.3 and 3.4: the traditional (3.8) and semi-adaptive (3.21)-(3.22) curves against k,
  // the fully-adaptive designs as markers at k = 1.
  const auto rows = adaptiveDesignDiagram(a.samples);
  std::vector<std::vector<double>> t33, t34;
  LineSeries trad{"traditional r_{REQ}/R (3.8)", {}, {}, "lines"};
  LineSeries semi_r{"semi-adaptive r_{REQ}/L (3.21b)", {}, {}, "dashed"};
  LineSeries semi_h{"semi-adaptive H/L (3.22)", {}, {}, "dashed"};
  LineSeries trad_a{"traditional", {}, {}, "lines"};
  LineSeries semi_a{"semi-adaptive", {}, {}, "dashed"};
  for (const AdaptiveDiagramRow& w : rows) {
    t33.push_back({w.k, w.traditional_r_over_R, w.semi_r_over_L, w.semi_h_over_l});
    t34.push_back({w.k, w.traditional_area_ratio, w.semi_area_ratio});
    trad.x.push_back(w.k), trad.y.push_back(w.traditional_r_over_R);
    semi_r.x.push_back(w.k), semi_r.y.push_back(w.semi_r_over_L);
    semi_h.x.push_back(w.k), semi_h.y.push_back(w.semi_h_over_l);
    trad_a.x.push_back(w.k), trad_a.y.push_back(w.traditional_area_ratio);
    semi_a.x.push_back(w.k), semi_a.y.push_back(w.semi_area_ratio);
  }
  writeTable(dir + "fig3_3.csv", {"k", "traditional_r_over_R", "semi_r_over_L", "semi_H_over_L"},
             t33);
  LinePlotOptions o;
  o.enhanced = true;  // subscripts
  o.title = "Fig. 3.3: layout size against force performance k = F_{REQ} / _iF_{max}";
  o.xlabel = "k = F_{REQ} / _iF_{max} (ratio)";
  o.ylabel = "(r_{REQ}/R)_{opt}, (r_{REQ}/L)_{opt}, (H/L)_{opt} (ratio)";
  o.xrange = {0, 1.02};
  o.yrange = {0, 1.05};
  o.key = "bottom left";
  linePlot({trad,
            semi_r,
            semi_h,
            {"adaptive triangular (1/√2)", {1.0}, {kTriangularRadiusRatio}, "asterisk"},
            {"adaptive circular (1)", {1.0}, {1.0}, "points"}},
           dir + "fig3_3", o);
  add(dir + "fig3_3", true);
  writeTable(dir + "fig3_4.csv", {"k", "traditional_area_ratio", "semi_area_ratio"}, t34);
  o.title = "Fig. 3.4: A_{us}/A_{tot} against force performance k";
  o.ylabel = "(A_{us}/A_{tot})_{opt} (ratio)";
  linePlot({trad_a,
            semi_a,
            {"adaptive triangular (2π/9)", {1.0}, {kTriangularAreaRatio}, "asterisk"},
            {"adaptive circular (1)", {1.0}, {1.0}, "points"}},
           dir + "fig3_4", o);
  add(dir + "fig3_4", true);

  // Fig. 3.8: the 4-cable square design against kappa_min^-1; adaptive designs at kappa^-1 = 1.
  const auto dex = squareDexterityDiagram(a.samples);
  std::vector<std::vector<double>> t38;
  LineSeries d_r{"traditional square design", {}, {}, "lines"};
  LineSeries d_a{"traditional square design", {}, {}, "lines"};
  for (const DexterityDiagramRow& w : dex) {
    t38.push_back({w.r_over_L, w.kappa_min, w.area_ratio});
    d_r.x.push_back(w.kappa_min), d_r.y.push_back(w.r_over_L);
    d_a.x.push_back(w.kappa_min), d_a.y.push_back(w.area_ratio);
  }
  writeTable(dir + "fig3_8.csv", {"r_over_L", "kappa_min_inv", "area_ratio"}, t38);
  o.title = "Fig. 3.8(a): (r_{REQ}/L)_{opt} against the dexterity κ(Ā)^{-1}_{min}";
  o.xlabel = "κ(Ā)^{-1}_{min} (ratio)";
  o.ylabel = "(r_{REQ}/L)_{opt} (ratio)";
  o.xrange = {dex.back().kappa_min - 0.02, 1.02};
  o.key = "bottom left";
  o.yrange = {0, 1.05};
  linePlot({d_r,
            {"adaptive square-like (1)", {1.0}, {1.0}, "asterisk"},
            {"adaptive circular (1)", {1.0}, {1.0}, "points"}},
           dir + "fig3_8a", o);
  files.push_back(dir + "fig3_8.csv");
  files.push_back(dir + "fig3_8a.png"), files.push_back(dir + "fig3_8a.svg");
  o.title = "Fig. 3.8(b): (A_{us}/A_{tot})_{opt} against the dexterity κ(Ā)^{-1}_{min}";
  o.ylabel = "(A_{us}/A_{tot})_{opt} (ratio)";
  linePlot({d_a,
            {"adaptive square-like (π/4)", {1.0}, {kSquareAdaptiveAreaRatio}, "asterisk"},
            {"adaptive circular (1)", {1.0}, {kCircularAdaptiveAreaRatio}, "points"}},
           dir + "fig3_8b", o);
  files.push_back(dir + "fig3_8b.png"), files.push_back(dir + "fig3_8b.svg");

  // Figs 3.6(b) and 3.2(b): iF/iF,max of the semi-adaptive and traditional designs.
  const AdaptiveDesign s = adaptiveDesign(AdaptiveDesignType::SemiAdaptive, semi_req);
  writeForceMap(s, dir + "fig3_6b",
                fmt::format("Fig. 3.6(b): semi-adaptive design, k = {:.4g}: iF / iF,max", s.k),
                a.points);
  add(dir + "fig3_6b", true);
  const AdaptiveDesign t = adaptiveDesign(AdaptiveDesignType::Traditional, trad_req);
  writeForceMap(t, dir + "fig3_2b",
                fmt::format("Fig. 3.2(b): traditional design, k = {:.4g}: iF / iF,max", t.k),
                a.points);
  add(dir + "fig3_2b", true);
  return files;
}

std::string mmText(double metres) {
  return fmt::format("{:.1f}", metres * 1e3);
}

int cmdAdaptive(const AdaptiveArgs& a) {
  if (a.samples < 2 || a.samples > 10001)
    throw Error(fmt::format("--samples: {} is outside [2, 10001]", a.samples));
  if (a.points < 11 || a.points > 2001)
    throw Error(fmt::format("--points: {} is outside [11, 2001]", a.points));
  AdaptiveRequirement base;
  base.r_req = a.r_req;
  base.f_req = a.f_req;
  base.f_max = a.f_max;
  AdaptiveRequirement trad_req = base, semi_req = base;
  trad_req.k = a.k_traditional;
  semi_req.k = a.k_semi;
  // The thesis' numbers apply to its example only.
  const bool example = a.r_req == 0.3 && a.f_req == 50 && a.f_max == 0 && a.k_traditional == 0.25 &&
                       a.k_semi == 0.4645;

  json j = {{"requirement",
             {{"r_req", a.r_req},
              {"f_req", a.f_req},
              {"k_traditional", a.k_traditional},
              {"k_semi", a.k_semi},
              {"f_max", a.f_max},
              {"kappa_req_inv", a.kappa}}},
            {"designs", json::array()}};
  std::vector<AdaptiveDesign> designs;
  std::vector<double> grid_min;
  for (AdaptiveDesignType t : kAdaptiveDesignTypes) {
    const AdaptiveDesign d =
        adaptiveDesign(t, t == AdaptiveDesignType::Traditional ? trad_req : semi_req);
    designs.push_back(d);
    json dj = designJson(d);
    // Numeric check of the closed form: iF over the required disc with the workspace module
    // (blocks placed by the planning rules (3.10), (3.11), (3.24a)).
    GridSpec disc;
    disc.shape = RegionShape::Circle;
    disc.radius = d.r_req;
    disc.points = {a.points | 1, a.points | 1, 1};  // odd: (0, +-r_REQ) are grid points
    const RobotModel m = adaptiveDesignModel(d);
    const RegionStatistics st = statistics(adaptiveForceGrid(d, m, disc), 0);
    dj["grid"] = {{"min_iF", st.min}, {"max_iF", st.max}, {"points", st.count}};
    grid_min.push_back(st.min);
    if (example) dj["thesis"] = thesisExample(t);
    j["designs"].push_back(dj);
  }
  // 3-DOF dexterity designs of 3.3 for the same r_REQ: traditional square (Fig. 3.8) and the
  // fully-adaptive square-like and circular designs (3.3.2, Fig. 3.9).
  const double rho = squareDesignRadiusRatio(a.kappa);
  json dex = json::array();
  dex.push_back({{"type", "square"},
                 {"kappa_req_inv", a.kappa},
                 {"size_ratio", rho},
                 {"L", a.r_req / rho},
                 {"area_ratio", squareDesignAreaRatio(rho)},
                 {"guides", 0},
                 {"guide_length", 0.0}});
  if (a.kappa == 0.8) dex.back()["thesis"] = {{"size_ratio", 0.465}, {"area_ratio", 0.170}};
  dex.push_back({{"type", "square-adaptive"},
                 {"kappa_req_inv", 1.0},
                 {"size_ratio", 1.0},
                 {"L", a.r_req},
                 {"area_ratio", kSquareAdaptiveAreaRatio},
                 {"guides", 2},
                 {"guide_length", 2 * a.r_req}});
  dex.push_back({{"type", "circular-adaptive"},
                 {"kappa_req_inv", 1.0},
                 {"size_ratio", 1.0},
                 {"L", a.r_req},
                 {"area_ratio", kCircularAdaptiveAreaRatio},
                 {"guides", 2},
                 {"guide_length", 4 * a.r_req}});
  j["dexterity_designs"] = dex;
  if (!a.out.empty()) j["files"] = writeFigures(a, semi_req, trad_req);
  if (a.json) {
    printJson(j);
    return 0;
  }

  fmt::print("adaptive designs of thesis 3.2 for r_REQ = {} mm, F_REQ = {} N (f_min = 0)\n",
             mmText(a.r_req), num(a.f_req));
  fmt::print("{:<14} {:>7} {:>9} {:>9} {:>9} {:>9} {:>8} {:>9} {:>13} {:>10}   {}\n", "design", "k",
             "f_max[N]", "R[mm]", "L[mm]", "H[mm]", "size", "Aus/Atot", "guides[mm]", "grid iF[N]",
             example ? "thesis 3.2.4" : "");
  for (size_t n = 0; n < designs.size(); ++n) {
    const AdaptiveDesign& d = designs[n];
    const bool semi = d.type == AdaptiveDesignType::SemiAdaptive;
    std::string th;
    if (example) {
      switch (d.type) {
        case AdaptiveDesignType::Traditional:
          th = "k = 0.25: R ~ 741 mm, f_max ~ 231 N";
          break;
        case AdaptiveDesignType::Triangular:
          th = "R ~ 424 mm, f_max ~ 58 N";
          break;
        case AdaptiveDesignType::Circular:
          th = "R = 300 mm, f_max ~ 58 N";
          break;
        case AdaptiveDesignType::SemiAdaptive:
          th = "\"k = 0.5\": L ~ 506 mm, H ~ 353 mm, f_max ~ 124 N";
          break;
      }
    }
    const std::string guides =
        d.guides ? fmt::format("{} x {:.1f}", d.guides, d.guide_length * 1e3) : "-";
    fmt::print(
        "{:<14} {:>7.4f} {:>9.1f} {:>9} {:>9} {:>9} {:>8.4f} {:>9.4f} {:>13} {:>10.4f}   {}\n",
        toString(d.type), d.k, d.f_max, semi ? "-" : mmText(d.R), semi ? mmText(d.L) : "-",
        semi ? mmText(d.H) : "-", d.size_ratio, d.area_ratio, guides, grid_min[n], th);
  }
  fmt::print(
      "size: r_REQ/R (r_REQ/L for the semi-adaptive design), Fig. 3.3; Aus/Atot: Fig. 3.4; grid "
      "iF: "
      "minimum of iF over the required disc on a {0} x {0} grid (workspace module)\n",
      a.points | 1);
  fmt::print(
      "\n3-DOF dexterity designs of thesis 3.3 (4 cables, circular platform) for the same "
      "r_REQ\n");
  fmt::print("{:<18} {:>9} {:>8} {:>9} {:>9} {:>13}   {}\n", "design", "kappa^-1", "r_REQ/L",
             "L[mm]", "Aus/Atot", "guides[mm]", a.kappa == 0.8 ? "thesis 3.3.3" : "");
  for (const json& w : dex) {
    const int g = w["guides"].get<int>();
    const std::string guides =
        g ? fmt::format("{} x {:.1f}", g, w["guide_length"].get<double>() * 1e3) : "-";
    const std::string th = w.contains("thesis") ? "r_REQ/L ~ 0.465, Aus/Atot ~ 0.170" : "";
    fmt::print("{:<18} {:>9.4f} {:>8.4f} {:>9} {:>9.4f} {:>13}   {}\n",
               w["type"].get<std::string>(), w["kappa_req_inv"].get<double>(),
               w["size_ratio"].get<double>(), mmText(w["L"].get<double>()),
               w["area_ratio"].get<double>(), guides, th);
  }
  if (j.contains("files"))
    fmt::print("\nwrote {}\n", fmt::join(j["files"].get<std::vector<std::string>>(), ", "));
  return 0;
}

// --- design task --------------------------------------------------------------------------------

/// Options of `design task`.
struct TaskArgs {
  std::string family = "ennaiem";
  std::string exercise;  // default: the family's task.exercise
  std::string evaluate;  // robot to evaluate instead of optimising
  std::string algorithm = "pso";
  std::string weights;  // "b1,b2,b3"; default: the family's task.weights
  std::string c1 = "bound";
  std::string out;
  std::string checkpoint, resume;
  std::vector<std::string> conditions;  // --condition, added to the family's task.conditions
  unsigned seed = 1;
  int population = 0;    // 0: the family's task.population
  int generations = -1;  // -1: the family's task.generations
  int threads = 0;
  int block = 10;
  bool pareto = false;
  double map_step = 0;  // > 0: the weight map of Fig. 8
  int map_generations = 50;
  bool quasi_static = false;
  bool json = false;
  bool quiet = false;
  bool mpi = false;
};

std::atomic<bool> g_stop{false};
extern "C" void onInterrupt(int) {
  g_stop = true;
}

/// The conditions' values, one object per condition.
json conditionsJson(const TaskEvaluator& ev, const TaskEvaluation& e) {
  json out = json::array();
  const auto& cs = ev.options().conditions;
  for (size_t k = 0; k < cs.size() && k < e.conditions.size(); ++k) {
    const ConditionResult& r = e.conditions[k];
    out.push_back({{"condition", cs[k].text(ev.samples().motion)},
                   {"value", r.value},
                   {"satisfied", r.satisfied},
                   {"binding", r.binding},
                   {"penalty", r.penalty},
                   {"term", r.term}});
  }
  return out;
}

json evaluationJson(const TaskEvaluator& ev, const TaskEvaluation& e) {
  return {{"F", e.objective},
          {"conditions", conditionsJson(ev, e)},
          {"penalty_conditions", e.penalty_conditions},
          {"condition_terms", e.condition_terms},
          {"condition_violations", e.condition_violations},
          {"weighted", e.weighted},
          {"C1", e.c1},
          {"C2", e.c2},
          {"C3", e.c3},
          {"C1_bound", e.c1_bound},
          {"C1_per_cable_max", e.c1_per_cable_max},
          {"penalties", {e.penalty_tension, e.penalty_angle, e.penalty_frame}},
          {"feasible", e.feasible()},
          {"points", e.points},
          {"tension_violations", e.tension_violations},
          {"angle_violations", e.angle_violations},
          {"frame_violations", e.frame_violations},
          {"kinematics_failures", e.kinematics_failures},
          {"min_tension", e.min_tension},
          {"max_tension", e.max_tension},
          {"max_tension_ratio", e.max_tension_ratio},
          {"min_angle_deg", e.min_angle / kDeg},
          {"min_angle_cable", e.min_angle_cable + 1},
          {"max_frame_distance", e.max_frame_distance},
          {"mean_stiffness_ratio", e.mean_stiffness_ratio},
          {"mean_dexterity", e.mean_dexterity},
          {"mean_tension", toJson(e.mean_tension)},
          {"peak_tension", toJson(e.peak_tension)}};
}

/// The constraints that bind (or nearly): what limits the design.
json bindingConstraints(const TaskEvaluator& ev, const Eigen::VectorXd& p,
                        const TaskEvaluation& e) {
  json b = json::array();
  const DesignFamily& f = ev.family();
  for (int i = 0; i < f.size(); ++i) {
    const FamilyParameter& q = f.parameters[static_cast<size_t>(i)];
    const double tol = 1e-6 * (q.upper - q.lower);
    if (p[i] <= q.lower + tol)
      b.push_back(fmt::format("{} at its lower bound {}", q.name, q.lower));
    if (p[i] >= q.upper - tol)
      b.push_back(fmt::format("{} at its upper bound {}", q.name, q.upper));
  }
  const double alim = ev.options().alpha_lim;
  if (e.min_angle < alim + 2 * kDeg)
    b.push_back(
        fmt::format("(9) cable-platform angle: min {:.2f} deg (cable c{}, point {}) vs "
                    "alpha_lim {:.1f} deg",
                    e.min_angle / kDeg, e.min_angle_cable + 1, e.min_angle_point, alim / kDeg));
  if (e.max_tension_ratio > 0.9)
    b.push_back(fmt::format("(8) T_max: peak tension {:.3f} N = {:.0f}% of T_max", e.max_tension,
                            100 * e.max_tension_ratio));
  if (ev.options().tensions == TensionChoice::MinimumNorm)
    b.push_back("(8) T_min: one cable at T_min at every point (minimum-norm tensions of (7))");
  if (e.tension_violations)
    b.push_back(fmt::format("(8) violated at {} points", e.tension_violations));
  if (e.angle_violations) b.push_back(fmt::format("(9) violated at {} points", e.angle_violations));
  if (e.frame_violations)
    b.push_back(fmt::format("(17) {} pulleys off the frame (up to {:.1f} mm)", e.frame_violations,
                            e.max_frame_distance * 1e3));
  const auto& cs = ev.options().conditions;
  for (size_t k = 0; k < cs.size() && k < e.conditions.size(); ++k)
    if (e.conditions[k].binding && cs[k].bound != TaskCondition::Bound::None)
      b.push_back(fmt::format("condition '{}': value {:.6g} ({})", cs[k].text(ev.samples().motion),
                              e.conditions[k].value,
                              e.conditions[k].satisfied ? "active" : "violated"));
  return b;
}

/// The design as a robot: workspace box widened to the exercise, pulley references opposite the
/// tangent points met along it (so the wrap angle stays continuous).
RobotModel designRobot(const TaskEvaluator& ev, const Eigen::VectorXd& p) {
  RobotSpec s = ev.family().spec(p);
  s.name = ev.family().name + "_task";
  s.description =
      fmt::format("task-based design of family '{}' (cablekit design task)", ev.family().name);
  s.source = "cablekit design task, " + ev.family().source;
  for (const Pose& x : ev.samples().poses) {
    s.workspace_min = s.workspace_min.cwiseMin(x);
    s.workspace_max = s.workspace_max.cwiseMax(x);
  }
  {
    const RobotModel m(s);
    KinematicsData kin(m);
    std::vector<Vec3> mean(s.cables.size(), Vec3::Zero());
    for (const Pose& x : ev.samples().poses)
      if (inverseKinematics(m, x, kin, kStructure) == KinematicsStatus::Ok)
        for (size_t i = 0; i < s.cables.size(); ++i)
          mean[i] += (kin.exit_point.col(static_cast<Eigen::Index>(i)) - s.cables[i].exit.point)
                         .normalized();
    for (size_t i = 0; i < s.cables.size(); ++i)
      if (s.cables[i].exit.type == FrameExit::Type::Pulley && mean[i].norm() > 0)
        s.cables[i].exit.reference = -mean[i].normalized();
  }
  return RobotModel(std::move(s));
}

void writeRows(const std::string& path, const std::string& header,
               const std::vector<std::vector<double>>& rows) {
  std::ofstream f(path);
  if (!f) throw Error("--out: cannot write " + path);
  f << header << '\n';
  for (const auto& r : rows) {
    for (size_t i = 0; i < r.size(); ++i) f << (i ? "," : "") << fmt::format("{:.12g}", r[i]);
    f << '\n';
  }
}

int cmdTask(const TaskArgs& a) {
  const DesignFamily family = loadDesignFamily(a.family);
  // The family's task defaults (Ennaiem Table 1).
  const FamilyTask& ft = family.task;
  const std::string exercise = !a.exercise.empty() ? a.exercise : ft.exercise;
  if (exercise.empty())
    throw Error(fmt::format("--exercise: family '{}' names no exercise; give one", family.name));
  TaskOptions to;
  to.alpha_lim = ft.alpha_lim;
  std::array<double, 3> w = ft.weights;
  if (!a.weights.empty()) {
    const auto v = parseList(a.weights, "--weights");
    if (v.size() != 3) throw Error("--weights: expected beta1,beta2,beta3");
    w = {v[0], v[1], v[2]};
  }
  to.weights = w;
  if (a.c1 == "bound") {
    to.c1_form = TensionCriterionForm::BoundNormalised;
  } else if (a.c1 == "per-cable-max") {
    to.c1_form = TensionCriterionForm::PerCableMax;
  } else {
    throw Error("--c1: expected 'bound' or 'per-cable-max', got '" + a.c1 + "'");
  }
  to.dynamics = !a.quasi_static;
  if (const std::string v = to.validate(); !v.empty()) throw Error("--weights: " + v);
  to.conditions = ft.conditions;
  for (const std::string& c : a.conditions) {
    try {
      to.conditions.push_back(parseTaskCondition(c, family.base.motion));
    } catch (const Error& e) {
      throw Error(std::string("--condition: ") + e.what());
    }
  }
  const Trajectory traj = loadTrajectory(exercise);
  const TaskEvaluator ev(family, taskSamples(traj), to);

  TaskOptimizeOptions oo;
  oo.algorithm = parseTaskAlgorithm(a.algorithm);
  oo.population = a.population > 0 ? a.population : ft.population;
  oo.generations = a.generations >= 0 ? a.generations : ft.generations;
  oo.seed = a.seed;
  oo.threads = a.threads;
  oo.block = a.block;
  oo.weights = w;
  oo.checkpoint = a.checkpoint;
  oo.resume = a.resume;
  oo.stop = &g_stop;
  // Progress (docs/cli.md): the generations done, with the best and the feasible share.
  const int rank = mpiRankSize().first;
  const bool silent = a.quiet || rank != 0;
  auto taskProgress = [](Progress& bar) {
    return [&bar](const TaskProgress& p) {
      bar.update(p.generations > 0 ? static_cast<double>(p.generation) / p.generations : 0.0,
                 fmt::format("gen {}/{}  evals {}  best {:.5f}  feasible {:.0f} %{}", p.generation,
                             p.generations, p.evaluations, p.best, 100 * p.feasible_fraction,
                             p.front_size ? fmt::format("  front {}", p.front_size) : ""));
    };
  };
  Progress optimiser(fmt::format("design task ({})", a.algorithm), silent);
  oo.progress = taskProgress(optimiser);
  // --mpi: every rank runs the same algorithm with the same seed; each batch of designs is split
  // across the ranks and every rank gets all the fitness values, so all stay in step. Rank 0
  // alone reports, checkpoints and writes.
  MpiShareTime mpiTime;
  long long batches = 0;
  if (a.mpi) {
    if (oo.algorithm == TaskAlgorithm::SADE || oo.algorithm == TaskAlgorithm::SGA)
      throw Error(fmt::format(
          "--mpi: --algorithm {} evaluates one design at a time (pagmo gives it no batch "
          "evaluator), so it cannot spread its designs over the ranks; use pso or nsga2",
          a.algorithm));
    oo.spread = [&](int n, int width, double* out, const std::function<void(int, int)>& evaluate) {
      const MpiShareTime t = shareAcrossRanks(
          n, width,
          [&](int first, int count) {
            evaluate(first, count);
            return out;
          },
          true);
      mpiTime += t;
      ++batches;
    };
    if (a.threads == 0) oo.threads = 1;  // one thread per rank
    oo.stop = nullptr;                   // a stop seen by one rank only would hang the others
    if (rank != 0) oo.checkpoint.clear(), oo.progress = {};
  }
  if (const std::string v = oo.validate(); !v.empty()) throw Error(v);
  g_stop = false;
  std::signal(SIGINT, onInterrupt);

  json j = {{"family", family.name},
            {"exercise", exercise},
            {"points", ev.samples().size()},
            {"weights", w},
            {"c1", a.c1},
            {"dynamics", to.dynamics},
            {"conditions",
             [&] {
               json c = json::array();
               for (const auto& q : to.conditions) c.push_back(q.text(family.base.motion));
               return c;
             }()},
            {"parameters", json::array()}};
  for (const auto& q : family.parameters)
    j["parameters"].push_back({{"name", q.name}, {"lower", q.lower}, {"upper", q.upper}});
  // The paper's own design for comparison (Ennaiem Table 3) when the family is Ennaiem's.
  if (family.name == "ennaiem") {
    const RobotModel star = loadRobot("ennaiem");
    const TaskEvaluation e = ev.evaluate(star);
    j["paper"] = {{"design", toJson(family.parametersOf(star.spec()))},
                  {"table3", {{"F", 0.35}, {"C1", 0.124}, {"C2", 0.588}, {"C3", 0.3}}},
                  {"evaluation", evaluationJson(ev, e)}};
  }

  Eigen::VectorXd best;
  TaskEvaluation be;
  TaskOptimizeResult run;
  const bool optimise = a.evaluate.empty();
  if (!optimise) {
    const RobotModel m = loadRobot(a.evaluate);
    best = family.parametersOf(m.spec());
    be = ev.evaluate(m);
    j["evaluated"] = a.evaluate;
  } else {
    run = optimizeTask(ev, oo);
    optimiser.done(run.status == TaskOptimizeStatus::Finished ? "" : "stopped");
    best = run.best;
    be = run.evaluation;
    j["algorithm"] = toString(oo.algorithm);
    j["population"] = oo.population;
    j["generations"] = run.generations_done;
    j["seed"] = oo.seed;
    j["status"] = run.status == TaskOptimizeStatus::Finished ? "finished" : "stopped";
    j["message"] = run.message;
    j["seconds"] = run.history.empty() ? 0.0 : run.history.back().seconds;
  }
  j["design"] = json::object();
  for (int i = 0; i < family.size(); ++i)
    j["design"][family.parameters[static_cast<size_t>(i)].name] = best[i];
  j["evaluation"] = evaluationJson(ev, be);
  j["binding"] = bindingConstraints(ev, best, be);

  // Pareto front of (14) (NSGA-II with the same population, generations and seed).
  TaskOptimizeResult front;
  if (a.pareto) {
    TaskOptimizeOptions po = oo;
    po.algorithm = TaskAlgorithm::NSGA2;
    po.population = (oo.population + 3) / 4 * 4;
    po.checkpoint.clear(), po.resume.clear();
    Progress pareto("design task: Pareto front (14), NSGA-II", silent);
    po.progress = taskProgress(pareto);
    front = optimizeTask(ev, po);
    pareto.done();
    j["pareto"] = json::array();
    for (int i : front.front)
      j["pareto"].push_back(
          {{"design", toJson(Eigen::VectorXd(front.population.row(i).transpose()))},
           {"C", toJson(Eigen::VectorXd(front.objectives.row(i).transpose()))}});
  }
  std::vector<WeightMapPoint> map;
  if (a.map_step > 0) {
    TaskOptimizeOptions mo = oo;
    mo.generations = a.map_generations;
    mo.progress = {};
    Progress bar("design task: weight map (Fig. 8)", silent);
    map = weightMap(ev, a.map_step, mo, [&](int k, int n) {
      bar.update(n > 0 ? static_cast<double>(k) / n : 0.0, fmt::format("{}/{} weights", k, n));
    });
    bar.done();
    j["weight_map"] = json::array();
    for (const auto& c : map)
      j["weight_map"].push_back({{"beta", c.weights},
                                 {"F", c.objective},
                                 {"C1", c.evaluation.c1},
                                 {"C2", c.evaluation.c2},
                                 {"C3", c.evaluation.c3},
                                 {"feasible", c.evaluation.feasible()}});
  }

  if (a.mpi && mpiTiming())
    fmt::print(stderr,
               "mpi rank {}/{}: {} batches of designs, compute {:.6f} s, wait {:.6f} s, "
               "allgather {:.6f} s ({:.3f} ms per batch)\n",
               rank, mpiRankSize().second, batches, mpiTime.compute, mpiTime.wait,
               mpiTime.communicate,
               batches ? 1e3 * mpiTime.communicate / static_cast<double>(batches) : 0.0);
  if (rank != 0) return 0;
  if (!a.out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.out, ec);
    if (ec) throw Error(fmt::format("--out: cannot create directory {}: {}", a.out, ec.message()));
    const std::string dir = (std::filesystem::path(a.out) / "").string();
    std::vector<std::string> files;
    const RobotModel robot = designRobot(ev, best);
    {
      std::ofstream f(dir + "design.yaml");
      f << "# " << robot.description() << "\n" << robotYaml(robot);
      if (!f) throw Error("--out: cannot write " + dir + "design.yaml");
      files.push_back(dir + "design.yaml");
    }
    if (optimise) {
      std::vector<std::vector<double>> rows;
      for (const auto& h : run.history)
        rows.push_back({double(h.generation), double(h.evaluations), h.best, h.mean,
                        h.feasible_fraction, double(h.front_size), h.seconds});
      writeRows(dir + "history.csv",
                "generation,evaluations,best,mean,feasible_fraction,front,seconds", rows);
      files.push_back(dir + "history.csv");
      LineSeries hs{"best F", {}, {}, "lines"};
      for (const auto& h : run.history) hs.x.push_back(h.generation), hs.y.push_back(h.best);
      LinePlotOptions o;
      o.title = fmt::format("{} run: best F (19) per generation", toString(oo.algorithm));
      o.xlabel = "generation";
      o.ylabel = "F (19), dimensionless";
      linePlot({hs}, dir + "history", o);
      files.push_back(dir + "history.png"), files.push_back(dir + "history.svg");
    }
    // Fig. 9: tensions, stiffness and dexterity along the trajectory for the chosen design.
    {
      TaskProfile prof;
      ev.evaluateGeneral(robot, &prof);
      std::vector<std::vector<double>> rows;
      const int n = ev.samples().size();
      std::vector<LineSeries> ts;
      for (int i = 0; i < robot.numCables(); ++i)  // the legend names the robot's cables
        ts.push_back({robot.cable(i).name, {}, {}, "lines"});
      LineSeries ks{"stiffness λ_{min}/λ_{max} (12)", {}, {}, "lines"},
          ds{"dexterity σ_{min}/σ_{max} (13)", {}, {}, "dashed"};
      for (int jj = 0; jj < n; ++jj) {
        const double time = ev.samples().times[static_cast<size_t>(jj)];
        std::vector<double> r{double(jj), time};
        for (int i = 0; i < robot.numCables(); ++i) {
          r.push_back(prof.tensions(i, jj));
          ts[static_cast<size_t>(i)].x.push_back(time),
              ts[static_cast<size_t>(i)].y.push_back(prof.tensions(i, jj));
        }
        r.push_back(prof.stiffness[static_cast<size_t>(jj)]);
        r.push_back(prof.dexterity[static_cast<size_t>(jj)]);
        r.push_back(prof.min_angle[static_cast<size_t>(jj)] / kDeg);
        ks.x.push_back(time), ks.y.push_back(prof.stiffness[static_cast<size_t>(jj)]);
        ds.x.push_back(time), ds.y.push_back(prof.dexterity[static_cast<size_t>(jj)]);
        rows.push_back(r);
      }
      std::string header = "point,t";
      for (int i = 0; i < robot.numCables(); ++i) header += fmt::format(",T{}", i + 1);
      writeRows(dir + "profile.csv", header + ",stiffness_ratio,dexterity,min_angle_deg", rows);
      files.push_back(dir + "profile.csv");
      if (n > 0) {  // the tension bounds of (7), the lowest one T_min
        const double t0 = ev.samples().times.front(), t1 = ev.samples().times.back();
        const double lo = robot.cable(0).f_min;
        ts.push_back({fmt::format("T_{{min}} = {} N", num(lo)), {t0, t1}, {lo, lo}, "dashed"});
      }
      LinePlotOptions o;
      o.title = fmt::format("Fig. 9(a): cable tensions of {} along {} (Ennaiem (7))",
                            enhancedLiteral(robot.name()), enhancedLiteral(exercise));
      o.xlabel = "t [s]";
      o.ylabel = "tension [N]";
      o.enhanced = true;
      o.key = "outside right top";
      linePlot(ts, dir + "fig9a_tensions", o);
      o.title = fmt::format("Fig. 9(b, c): stiffness ratio and dexterity of {} along {}",
                            enhancedLiteral(robot.name()), enhancedLiteral(exercise));
      o.ylabel = "ratio (dimensionless)";
      o.yrange = {0, 1.05};
      o.key = "bottom right";
      linePlot({ks, ds}, dir + "fig9bc_stiffness_dexterity", o);
      for (const char* s : {"fig9a_tensions", "fig9bc_stiffness_dexterity"})
        files.push_back(dir + s + ".png"), files.push_back(dir + s + ".svg");
    }
    if (a.pareto) {
      std::vector<std::vector<double>> rows;
      LineSeries p12{"C1 vs C2", {}, {}, "points"}, p13{"C1 vs C3", {}, {}, "points"},
          p32{"C3 vs C2", {}, {}, "points"};
      for (int i : front.front) {
        std::vector<double> r;
        for (Eigen::Index k = 0; k < front.population.cols(); ++k)
          r.push_back(front.population(i, k));
        for (int k = 0; k < 3; ++k) r.push_back(front.objectives(i, k));
        rows.push_back(r);
        p12.x.push_back(front.objectives(i, 0)), p12.y.push_back(front.objectives(i, 1));
        p13.x.push_back(front.objectives(i, 0)), p13.y.push_back(front.objectives(i, 2));
        p32.x.push_back(front.objectives(i, 2)), p32.y.push_back(front.objectives(i, 1));
      }
      std::string header;
      for (const auto& q : family.parameters) header += q.name + ",";
      writeRows(dir + "pareto.csv", header + "C1,C2,C3", rows);
      files.push_back(dir + "pareto.csv");
      if (!front.front.empty()) {
        std::vector<std::array<double, 3>> pts;
        for (int i : front.front)
          pts.push_back({front.objectives(i, 0), front.objectives(i, 1), front.objectives(i, 2)});
        Scatter3Options so;
        so.title = "Fig. 6: Pareto front of (14) (NSGA-II)";
        so.labels = {"C1 (cable tension)", "C2 (elastic stiffness)", "C3 (dexterity)"};
        scatter3(pts, dir + "fig6_pareto", so);
        files.push_back(dir + "fig6_pareto.png"), files.push_back(dir + "fig6_pareto.svg");
        LinePlotOptions o;
        const std::array<std::tuple<LineSeries*, const char*, const char*, const char*>, 3> pr{
            {{&p12, "fig7_c1_c2", "C1 (cable tension)", "C2 (elastic stiffness)"},
             {&p13, "fig7_c1_c3", "C1 (cable tension)", "C3 (dexterity)"},
             {&p32, "fig7_c3_c2", "C3 (dexterity)", "C2 (elastic stiffness)"}}};
        for (const auto& [ser, stem, xl, yl] : pr) {
          o.title = fmt::format("Fig. 7: Pareto front of (14), {} vs {}", yl, xl);
          o.xlabel = xl, o.ylabel = yl;
          linePlot({*ser}, dir + stem, o);
          files.push_back(dir + stem + ".png"), files.push_back(dir + stem + ".svg");
        }
        // Fig. 7 (last panel): histogram of each criterion over the front, 50 bins on [0, 1].
        constexpr int kBins = 50;
        std::vector<LineSeries> hist;
        for (int k = 0; k < 3; ++k) {
          LineSeries h{fmt::format("C{}", k + 1), {}, std::vector<double>(kBins, 0.0), "boxes"};
          for (int b = 0; b < kBins; ++b) h.x.push_back((b + 0.5) / kBins);
          for (int i : front.front) {
            const int b =
                std::clamp(static_cast<int>(front.objectives(i, k) * kBins), 0, kBins - 1);
            h.y[static_cast<size_t>(b)] += 1;
          }
          hist.push_back(std::move(h));
        }
        o.title = "Fig. 7: histograms of the criteria over the Pareto front";
        o.xlabel = "criterion value (dimensionless)";
        o.ylabel = "designs (count)";
        o.xrange = {0, 1};
        linePlot(hist, dir + "fig7_histograms", o);
        files.push_back(dir + "fig7_histograms.png"), files.push_back(dir + "fig7_histograms.svg");
      }
    }
    if (!map.empty()) {
      std::vector<std::vector<double>> rows;
      for (const auto& c : map)
        rows.push_back({c.weights[0], c.weights[1], c.weights[2], c.objective, c.evaluation.c1,
                        c.evaluation.c2, c.evaluation.c3, c.evaluation.feasible() ? 1.0 : 0.0});
      writeRows(dir + "weight_map.csv", "beta1,beta2,beta3,F,C1,C2,C3,feasible", rows);
      files.push_back(dir + "weight_map.csv");
      // Fig. 8 (a)-(d): each quantity over the (beta1, beta2) simplex, beta3 = 1 - beta1 - beta2.
      const char* names[] = {"C1", "C2", "C3", "F"};
      const char* what[] = {"cable tension criterion C1 (11)",
                            "elastic stiffness criterion C2 (12)", "dexterity criterion C3 (13)",
                            "objective F (19)"};
      std::vector<double> b1, b2;
      for (const auto& c : map) b1.push_back(c.weights[0]), b2.push_back(c.weights[1]);
      for (int q = 0; q < 4; ++q) {
        std::vector<double> v;
        for (const auto& c : map)
          v.push_back(q == 0   ? c.evaluation.c1
                      : q == 1 ? c.evaluation.c2
                      : q == 2 ? c.evaluation.c3
                               : c.objective);
        ValueMapOptions o;
        o.title = fmt::format("Fig. 8({}): {} of the PSO optimum (β_3 = 1 - β_1 - β_2)",
                              char('a' + q), what[q]);
        o.xlabel = "weight β_1";
        o.ylabel = "weight β_2";
        o.enhanced = true;
        o.label = names[q];
        const std::string stem = fmt::format("fig8{}_{}", char('a' + q), names[q]);
        valueMap(b1, b2, v, dir + stem, o);
        files.push_back(dir + stem + ".png"), files.push_back(dir + stem + ".svg");
      }
    }
    j["files"] = files;
    {
      std::ofstream f(dir + "report.json");
      f << j.dump(2) << '\n';
    }
  }

  std::string txt;
  txt += fmt::format(
      "task-based design: family '{}', exercise '{}' ({} points), weights {}, C1 {}{}\n",
      family.name, exercise, ev.samples().size(), fmt::join(w, "/"), a.c1,
      to.dynamics ? "" : ", quasi-static");
  if (optimise)
    txt += fmt::format("{}: {}, seed {}\n", toString(oo.algorithm), run.message, oo.seed);
  auto row = [&](const std::string& name, const Eigen::VectorXd& p, const TaskEvaluation& e) {
    std::string d;
    for (int i = 0; i < family.size(); ++i) d += fmt::format("{}{:.4f}", i ? ", " : "", p[i]);
    return fmt::format(
        "{:<12} [{}]\n{:<12} F {:.4f} (criteria {:.4f})  C1 {:.4f} (per-cable max {:.4f})  C2 "
        "{:.4f}  C3 {:.4f}  {}\n",
        name, d, "", e.objective, e.weighted, e.c1, e.c1_per_cable_max, e.c2, e.c3,
        e.feasible() ? "feasible"
                     : fmt::format("violates (8) at {} points, (9) at {}, (17) {} pulleys{}",
                                   e.tension_violations, e.angle_violations, e.frame_violations,
                                   e.condition_violations
                                       ? fmt::format(", {} conditions", e.condition_violations)
                                       : ""));
  };
  txt += row(optimise ? "best design" : a.evaluate, best, be);
  txt += fmt::format(
      "{:<12} T {:.3f}..{:.3f} N, min alpha {:.2f} deg, mean stiffness ratio {:.3f}, mean "
      "dexterity {:.3f}\n",
      "", be.min_tension, be.max_tension, be.min_angle / kDeg, be.mean_stiffness_ratio,
      be.mean_dexterity);
  for (size_t k = 0; k < to.conditions.size() && k < be.conditions.size(); ++k) {
    const ConditionResult& r = be.conditions[k];
    const TaskCondition& c = to.conditions[k];
    txt += fmt::format(
        "{:<12} condition '{}': {:.6g}{}{}{}\n", "", c.text(family.base.motion), r.value,
        c.bound == TaskCondition::Bound::None ? ""
        : r.satisfied                         ? (r.binding ? ", holds (active)" : ", holds")
                                              : ", violated",
        r.penalty > 0 ? fmt::format(", penalty {:.4g}", r.penalty) : "",
        c.goal != TaskCondition::Goal::None ? fmt::format(", term {:.6g}", r.term) : "");
  }
  if (j.contains("paper")) {
    const RobotModel star = loadRobot("ennaiem");
    txt += row("paper I*", family.parametersOf(star.spec()), ev.evaluate(star));
    txt += fmt::format("{:<12} Table 3: F 0.35  C1 0.124  C2 0.588  C3 0.3\n", "");
  }
  txt += "binding constraints:\n";
  for (const auto& b : j["binding"]) txt += "  " + b.get<std::string>() + "\n";
  if (a.pareto)
    txt +=
        fmt::format("Pareto front (14): {} feasible non-dominated designs\n", front.front.size());
  if (!map.empty()) txt += fmt::format("weight map: {} PSO runs\n", map.size());
  if (!a.out.empty()) {
    const std::string dir = (std::filesystem::path(a.out) / "").string();
    std::ofstream f(dir + "report.txt");
    f << txt;
    txt += fmt::format("wrote {}report.txt, {}\n", dir,
                       fmt::join(j["files"].get<std::vector<std::string>>(), ", "));
  }
  std::signal(SIGINT, SIG_DFL);
  if (a.json) {
    printJson(j);
  } else {
    fmt::print("{}", txt);
  }
  return optimise && run.status == TaskOptimizeStatus::Stopped ? 130 : 0;
}

}  // namespace

void addDesignCommands(CLI::App& app, int& rc) {
  auto a = std::make_shared<AdaptiveArgs>();
  auto* design = app.add_subcommand("design", "design methods (thesis ch. 3)");
  design->require_subcommand(1);
  auto* adaptive = design->add_subcommand(
      "adaptive",
      "traditional, fully-adaptive and semi-adaptive designs for a required disc and force, with "
      "the design diagrams of thesis 3.2-3.3");
  adaptive->add_option("--r-req", a->r_req, "radius r_REQ of the required disc [m] (default 0.3)");
  adaptive->add_option("--f-req", a->f_req, "required isotropic force F_REQ [N] (default 50)");
  adaptive->add_option("--k-traditional", a->k_traditional,
                       "k = F_REQ / iF,max of the traditional design, in (0, 1) (default 0.25)");
  adaptive->add_option("--k-semi", a->k_semi,
                       "k of the semi-adaptive design, in (0, 1) (default 0.4645)");
  adaptive->add_option("--f-max", a->f_max,
                       "cable tension limit [N]: fixes k for every design (default: from k)");
  adaptive->add_option("--kappa", a->kappa,
                       "required dexterity kappa_REQ^-1 of the 3-DOF square design (default 0.8)");
  adaptive->add_option("--samples", a->samples,
                       "points of each design-diagram curve (default 101)");
  adaptive->add_option("--points", a->points,
                       "grid points per side of the iF maps of Figs 3.2(b), 3.6(b) (default 201)");
  adaptive->add_option("--out", a->out,
                       "directory for Figs 3.3, 3.4, 3.8 (CSV, PNG, SVG) and the maps of Figs "
                       "3.2(b), 3.6(b)");
  adaptive->add_flag("--json", a->json, "print one JSON document");
  adaptive->callback([a, &rc] { rc = cmdAdaptive(*a); });

  auto t = std::make_shared<TaskArgs>();
  auto* task = design->add_subcommand(
      "task",
      "task-based design (Ennaiem et al.): optimise a design family along an exercise with PSO, "
      "NSGA-II Pareto front and weight map; writes the design as a robot file");
  task->add_option("--family", t->family,
                   "design family: built-in name or .yaml (default ennaiem)");
  task->add_option("--exercise", t->exercise,
                   "trajectory: built-in exercise or file (default: the family's)");
  task->add_option("--evaluate", t->evaluate,
                   "evaluate this robot (name or .yaml) instead of optimising");
  task->add_option("--algorithm", t->algorithm, "pso (default), nsga2, sade, sga");
  task->add_option("--weights", t->weights,
                   "beta1,beta2,beta3 of (19), sum 1 (default: the family's)");
  task->add_option("--c1", t->c1,
                   "reading of (11): bound (mean / T_max, default) or per-cable-max");
  task->add_option("--seed", t->seed, "random seed (default 1): same seed, same result");
  task->add_option("--population", t->population, "population size (default: the family's, 100)");
  task->add_option("--generations", t->generations, "generations (default: the family's, 200)");
  task->add_option("--threads", t->threads, "evaluation threads (default 0: every core)");
  task->add_option("--block", t->block,
                   "generations between checkpoints and progress updates (10)");
  task->add_option("--checkpoint", t->checkpoint,
                   "write the population to this file after every block");
  task->add_option("--resume", t->resume, "continue from a population file of --checkpoint");
  task->add_flag("--pareto", t->pareto, "also the Pareto front of (14) with NSGA-II (Figs 6-7)");
  task->add_option("--weight-map", t->map_step,
                   "also the weight map of Fig. 8 with this beta step (e.g. 0.1)");
  task->add_option("--map-generations", t->map_generations,
                   "PSO generations per weight-map cell (50)");
  task->add_option("--condition", t->conditions,
                   "a condition on an analysis index, repeatable, e.g. 'iF >= 5 along trajectory', "
                   "'closure measure >= 0.1 over rect:-0.2,0.2,-0.2,0.2', 'maximise 0.1 dexterity "
                   "mean along trajectory' (docs/task-design.md)");
  task->add_flag("--quasi-static", t->quasi_static,
                 "tensions without the trajectory's velocities and accelerations");
  task->add_option("--out", t->out,
                   "directory for design.yaml, report.json/txt, history, Pareto, maps, Fig. 9");
  task->add_flag("--json", t->json, "print one JSON document");
  task->add_flag("--quiet", t->quiet, "no progress on stderr");
  task->add_flag("--mpi", t->mpi,
                 "spread each population over the ranks of mpirun, one thread each unless "
                 "--threads (pso, nsga2; rank 0 reports)");
  task->callback([t, &rc] {
    const MpiSession mpi(t->mpi);
    rc = mpi.run([&] { return cmdTask(*t); });
  });
}

}  // namespace cablekit::cli
