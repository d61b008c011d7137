// cablekit design adaptive: the adaptive-design theory of thesis ch. 3 (docs/adaptive-design.md).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "cablekit/design/adaptive.hpp"
#include "cablekit/error.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "format.hpp"
#include "plot.hpp"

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
  LineSeries trad{"traditional r_REQ/R (3.8)", {}, {}, "lines"};
  LineSeries semi_r{"semi-adaptive r_REQ/L (3.21b)", {}, {}, "dashed"};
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
  o.title = "Fig. 3.3: layout size against force performance k = F_REQ / iF,max";
  o.xlabel = "k = F_REQ / iF,max";
  o.ylabel = "(r_REQ/R)_opt, (r_REQ/L)_opt, (H/L)_opt";
  o.xrange = {0, 1.02};
  o.yrange = {0, 1.05};
  o.key = "bottom left";
  linePlot({trad,
            semi_r,
            semi_h,
            {"adaptive triangular (1/sqrt 2)", {1.0}, {kTriangularRadiusRatio}, "asterisk"},
            {"adaptive circular (1)", {1.0}, {1.0}, "points"}},
           dir + "fig3_3", o);
  add(dir + "fig3_3", true);
  writeTable(dir + "fig3_4.csv", {"k", "traditional_area_ratio", "semi_area_ratio"}, t34);
  o.title = "Fig. 3.4: A_us/A_tot against force performance k";
  o.ylabel = "(A_us/A_tot)_opt";
  linePlot({trad_a,
            semi_a,
            {"adaptive triangular (2 pi/9)", {1.0}, {kTriangularAreaRatio}, "asterisk"},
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
  o.title = "Fig. 3.8(a): (r_REQ/L)_opt against the dexterity kappa(A_bar)^-1_min";
  o.xlabel = "kappa(A_bar)^-1_min";
  o.ylabel = "(r_REQ/L)_opt";
  o.xrange = {dex.back().kappa_min - 0.02, 1.02};
  o.key = "bottom left";
  o.yrange = {0, 1.05};
  linePlot({d_r,
            {"adaptive square-like (1)", {1.0}, {1.0}, "asterisk"},
            {"adaptive circular (1)", {1.0}, {1.0}, "points"}},
           dir + "fig3_8a", o);
  files.push_back(dir + "fig3_8.csv");
  files.push_back(dir + "fig3_8a.png"), files.push_back(dir + "fig3_8a.svg");
  o.title = "Fig. 3.8(b): (A_us/A_tot)_opt against the dexterity kappa(A_bar)^-1_min";
  o.ylabel = "(A_us/A_tot)_opt";
  linePlot({d_a,
            {"adaptive square-like (pi/4)", {1.0}, {kSquareAdaptiveAreaRatio}, "asterisk"},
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
}

}  // namespace cablekit::cli
