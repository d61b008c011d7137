// cablekit workspace, compare (thesis 2.5, Table 2.1).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <limits>
#include "cablekit/cablekit.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "format.hpp"
#include "mpi.hpp"
#include "plot.hpp"
#include "progress.hpp"

namespace cablekit::cli {
namespace {

using nlohmann::json;

/// Labels of the comparison's channels on maps (thesis Figs 2.6-2.11).
const char* comparisonLabel(const std::string& key) {
  if (key == "iF") return "i_F / i_F,max (thesis Fig. 2.6)";
  if (key == "iM") return "i_M / i_M,max (Fig. 2.7)";
  if (key == "iI") return "i_I, force-moment coupling (Fig. 2.8)";
  if (key == "P") return "P / P_min, f_max = 10 f_min (Fig. 2.9)";
  if (key == "dexterity") return "dexterity 1/kappa(A_bar) (Fig. 2.10)";
  return "inertial isotropy 1/kappa(Lambda_bar) (Fig. 2.11)";
}

int cmdCompare(const std::vector<std::string>& robots, int points, bool asJson,
               const std::string& mapsDir, const std::string& orientations, int mapPoints, bool mpi,
               bool quiet) {
  if (robots.empty())
    throw Error("compare: give one or more robots, e.g. cablekit compare feriba3 cddr cdhd");
  if (points < 11 || points > 2001)
    throw Error(fmt::format("--points: {} is outside [11, 2001]", points));
  if (mapPoints < 11 || mapPoints > 2001)
    throw Error(fmt::format("--map-points: {} is outside [11, 2001]", mapPoints));
  std::vector<double> thetas = {-30, 0, 30};
  if (!orientations.empty()) thetas = parseList(orientations, "--orientations");
  const auto& keys = planarComparisonNames();
  json out = {{"robots", json::object()}};
  // With --mpi every rank evaluates its share of each grid and rank 0 alone writes and prints.
  const bool root = mpiRankSize().first == 0;
  // One step per grid: each robot's table grid, then its maps.
  const double steps =
      static_cast<double>(robots.size()) * (1 + (mapsDir.empty() ? 0 : thetas.size()));
  double done = 0;
  Progress progress("compare", quiet || !root);
  auto grid = [&](const RobotModel& r, const PlanarComparisonSetup& s, int n, double theta,
                  bool reference_only) {
    if (!mpi) return planarComparisonGrid(r, s, n, theta, reference_only);
    GridResult g;
    evaluateGridAcrossRanks(r, planarComparisonSpec(r, s, n, theta), planarComparisonNames(),
                            planarComparisonIndices(s, reference_only), g);
    return g;
  };
  if (!mapsDir.empty() && root) {
    std::error_code ec;
    std::filesystem::create_directories(mapsDir, ec);
    if (ec) throw Error(fmt::format("--maps: cannot create folder {}: {}", mapsDir, ec.message()));
  }
  std::vector<std::string> order;  // the text table follows the command line
  for (const std::string& name : robots) {
    const RobotModel r = loadRobot(name);
    order.push_back(r.name());
    const PlanarComparisonSetup s = planarComparisonSetup(r);
    progress.update(done / steps, r.name() + ": Table 2.1 grid");
    const GridResult res = grid(r, s, points, r.home()[2], true);
    ++done;
    json rj = json::object();
    for (int c = 0; c < 6; ++c) {
      const RegionStatistics st = statistics(res, c);
      rj[keys[static_cast<size_t>(c)]] = {
          {"max", st.max}, {"min", st.min}, {"mean", st.mean}, {"sd", st.sd}, {"points", st.count}};
    }
    out["robots"][r.name()] = rj;
    if (const auto t = thesisTable21(r.name()); !t.empty())
      for (const auto& [k, v] : t) out["thesis"][r.name()][k] = v;
    out["settings"][r.name()] = {{"side", s.side},
                                 {"reference_radius", s.reference_radius},
                                 {"attachment_radius", s.attachment_radius},
                                 {"L_A", s.characteristic_length},
                                 {"L_Lambda", s.inertial_length},
                                 {"grid_points", points}};
    if (mapsDir.empty()) continue;
    // Figs 2.6-2.11: the whole square at each orientation, the reference circle drawn.
    for (const double deg : thetas) {
      progress.update(done / steps, fmt::format("{}: maps at {:+.0f} deg", r.name(), deg));
      const GridResult map = grid(r, s, mapPoints, deg * kDeg, false);
      ++done;
      if (!root) continue;
      const std::string angle = fmt::format("theta{}{}", deg < 0 ? "m" : "p",
                                            static_cast<int>(std::lround(std::fabs(deg))));
      {  // one CSV per orientation with the six indices
        const std::string path = fmt::format("{}/{}_{}.csv", mapsDir, r.name(), angle);
        std::ofstream csv(path);
        if (!csv) throw Error("--maps: cannot write " + path);
        writeCsv(r, map, csv);
        out["csv"].push_back(path);
      }
      for (int c = 0; c < 6; ++c) {
        const std::string& k = keys[static_cast<size_t>(c)];
        const std::string stem = fmt::format("{}/{}_{}_{}", mapsDir, r.name(), k, angle);
        MapOptions mo;
        mo.title = fmt::format("{}: {} at theta_e = {} deg", r.name(), k, num(deg));
        mo.label = comparisonLabel(k);
        mo.reference_radius = s.reference_radius, mo.reference_centre = s.centre;
        if (k == "P") {  // Fig. 2.9: 1 to 10, larger ratios saturate
          mo.levels = {1.1, 1.25, 1.5, 2, 3, 4, 6, 8, 10};
          mo.colour_range = {1, 10};
        }
        contourMap(r, map, c, stem, mo);
        out["maps"].push_back(stem + ".png");
      }
    }
  }
  progress.update(1.0);
  progress.done();
  if (!root) return 0;
  if (asJson) {
    printJson(out);
    return 0;
  }
  fmt::print(
      "thesis 2.5 comparison at theta = 0 over the reference circle of radius l/4 ({} x {} grid)\n",
      points, points);
  fmt::print("{:<10} {:<10} {:>31}   {:>27}\n", "robot", "index", "cablekit max / min / mean / sd",
             "thesis Table 2.1");
  for (const std::string& name : order) {
    const json& rj = out["robots"][name];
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
  if (!mapsDir.empty())
    fmt::print("wrote {} maps (PNG and SVG) and {} CSV files to {}\n", out["maps"].size(),
               out["csv"].size(), mapsDir);
  return 0;
}

/// Options of `cablekit workspace` besides the robot ones.
struct WorkspaceArgs {
  std::string index = "closure", rect, circle, base, out, sweep, reduce = "worst", wrench, box;
  int points = 101;
  double f_min = std::nan(""), f_max = std::nan(""), above = std::nan("");
  bool mpi = false;
  bool quiet = false;
};

int cmdWorkspace(const RobotArgs& ra, const WorkspaceArgs& a) {
  const RobotModel r = loadRobot(ra.robot);
  auto [lo, hi] = tensionLimits(r);
  if (std::isfinite(a.f_min)) lo.setConstant(a.f_min);
  if (std::isfinite(a.f_max)) hi.setConstant(a.f_max);
  PoseIndexSettings is{lo, hi, readWrench(r, a.wrench, "--wrench"), readWrench(r, a.box, "--box")};
  for (int i = 0; i < r.numCables(); ++i)
    if (!(lo[i] <= hi[i]))
      throw Error(fmt::format("--f-min/--f-max: cable '{}' would have f_min {} > f_max {}",
                              r.cable(i).name, lo[i], hi[i]));
  PoseIndex index;
  try {
    index = poseIndex(a.index, is);
  } catch (const Error& e) {
    throw Error(std::string("--index: ") + e.what());
  }
  const PoseIndex* fn = &index;
  if (a.points < 2 || a.points > 2001)
    throw Error(fmt::format("--points: {} is outside [2, 2001]", a.points));
  GridSpec g;
  g.points = {a.points, a.points, 1};
  if (!a.base.empty()) g.base = readPose(r, a.base, ra.mm_deg, "--base");
  g.sweep = readSweep(r, a.sweep, ra.mm_deg, a.reduce);
  const double f = ra.mm_deg ? 1e-3 : 1.0;
  if (!a.circle.empty()) {
    const auto v = parseList(a.circle, "--circle");
    if (v.size() != 3) throw Error("--circle: expected cx,cy,radius");
    g.shape = RegionShape::Circle;
    g.centre = {v[0] * f, v[1] * f};
    g.radius = v[2] * f;
  } else {
    std::vector<double> v;
    if (a.rect.empty()) {
      v = {r.workspaceMin()[0], r.workspaceMax()[0], r.workspaceMin()[1], r.workspaceMax()[1]};
    } else {
      v = parseList(a.rect, "--rect");
      if (v.size() != 4) throw Error("--rect: expected xmin,xmax,ymin,ymax");
      for (double& x : v) x *= f;
    }
    g.lo = {v[0], v[2], 0};
    g.hi = {v[1], v[3], 0};
  }
  if (const std::string e = g.validate(r); !e.empty()) throw Error("workspace: " + e);
  // The grid reports its own progress; across ranks each rank's share would, so none does.
  Progress progress("workspace " + r.name(), a.quiet || a.mpi);
  GridOptions opts;
  opts.progress = [&progress](double d) { progress.update(d); };
  GridResult res;
  if (a.mpi) {
    if (!evaluateGridAcrossRanks(r, g, {fn->name}, fn->f, res)) return 0;  // rank 0 reports
  } else {
    res = evaluateGrid(r, g, {fn->name}, fn->f, opts);
  }
  progress.done();
  const RegionStatistics st = statistics(res);
  int inside = 0;
  for (int i = 0; i < g.size(); ++i) inside += g.inside(i);
  json j = {
      {"robot", r.name()},
      {"index", fn->name},
      {"points", inside},
      {"defined", st.count},
      {"statistics",
       st.count > 0 ? json{{"max", st.max}, {"min", st.min}, {"mean", st.mean}, {"sd", st.sd}}
                    : json{{"max", nullptr}, {"min", nullptr}, {"mean", nullptr}, {"sd", nullptr}}},
      {"area_defined", regionMeasure(res, 0, -std::numeric_limits<double>::infinity())}};
  if (!a.sweep.empty()) j["sweep"] = {{"spec", a.sweep}, {"reduction", a.reduce}};
  if (std::isfinite(a.above))
    j["area_above"] = {{"threshold", a.above}, {"area", regionMeasure(res, 0, a.above)}};
  // The numbers first: a map that cannot be drawn must not lose them.
  std::string plotError;
  if (!a.out.empty()) {
    {
      std::ofstream csv(a.out + ".csv");
      if (!csv) throw Error("--out: cannot write " + a.out + ".csv");
      writeCsv(r, res, csv);
    }
    j["files"] = {a.out + ".csv"};
    if (st.count == 0) {
      plotError = fmt::format(
          "--out: {} is defined at none of the {} grid points ({}), so no map was drawn; wrote "
          "only {}.csv",
          fn->name, inside,
          fn->name == "closure" ? "the robot is not wrench-closed anywhere in the region"
                                : "undefined everywhere in the region",
          a.out);
    } else {
      MapOptions mo;
      // The index's label names its options (--wrench, --box); the figure names their values.
      std::string label = fn->label;
      for (const auto& [opt, value] :
           {std::pair<std::string, std::string>{"--wrench", a.wrench}, {"--box", a.box}})
        if (const size_t at = label.find(opt); at != std::string::npos)
          label.replace(at, opt.size(),
                        fmt::format("{} ({})", opt == "--box" ? "half-widths" : "wrench",
                                    value.empty() ? "0" : value));
      mo.title = fmt::format("{}: {}", r.name(), label);
      if (!a.sweep.empty()) mo.title += fmt::format(" ({} over {})", a.reduce, a.sweep);
      mo.label = label;
      if (g.shape == RegionShape::Circle)
        mo.reference_radius = g.radius, mo.reference_centre = g.centre;
      if (std::isfinite(a.above)) {  // the usual levels on a round step, and the threshold's
        const double span = st.max - st.min, raw = span > 0 ? span / 8 : 1;
        const double mag = std::pow(10.0, std::floor(std::log10(raw))), q = raw / mag;
        const double step = mag * (q < 1.5 ? 1 : q < 3.5 ? 2 : q < 7.5 ? 5 : 10);
        for (double v = std::ceil(st.min / step) * step; v <= st.max; v += step)
          if (std::abs(v - a.above) > 0.25 * step) mo.levels.push_back(v);
        mo.levels.push_back(a.above);
        mo.highlight = a.above;
        mo.highlight_label = fmt::format("{} = {} (bounds the area above)", fn->name, num(a.above));
      }
      try {
        contourMap(r, res, 0, a.out, mo);
        j["files"] = {a.out + ".csv", a.out + ".png", a.out + ".svg"};
      } catch (const Error& e) {
        plotError = fmt::format("--out: {}; wrote only {}.csv", e.what(), a.out);
      }
    }
  }
  if (ra.json) {
    if (!plotError.empty()) j["error"] = plotError;
    printJson(j);
  } else {
    fmt::print("robot {}: {} over {} grid points ({} defined)\n", r.name(), fn->label, inside,
               st.count);
    if (!a.sweep.empty())
      fmt::print("sweep {}: {} value over the swept poses\n", a.sweep, a.reduce);
    if (st.count > 0)
      fmt::print("max {}  min {}  mean {}  sd {}\n", num(st.max), num(st.min), num(st.mean),
                 num(st.sd));
    else
      fmt::print("max, min, mean, sd: n/a ({} is defined at no grid point)\n", fn->name);
    fmt::print("area where defined: {} m^2\n", num(j["area_defined"].get<double>()));
    if (std::isfinite(a.above))
      fmt::print("area where {} >= {}: {} m^2\n", fn->name, num(a.above),
                 num(j["area_above"]["area"].get<double>()));
    if (!a.out.empty() && plotError.empty()) fmt::print("wrote {0}.csv, {0}.png, {0}.svg\n", a.out);
  }
  std::fflush(stdout);
  if (!plotError.empty()) throw Error(plotError);
  return 0;
}
}  // namespace

}  // namespace cablekit::cli

namespace cablekit::cli {

void addWorkspaceCommands(CLI::App& app, int& rc) {
  auto ra = std::make_shared<RobotArgs>();
  auto a = std::make_shared<WorkspaceArgs>();
  auto* workspace = app.add_subcommand(
      "workspace", "evaluate an index or condition over a grid of poses, with maps");
  addRobotArgs(workspace, *ra);
  workspace->add_option("--index", a->index,
                        "closure, feasible, tension, capacity, angle, condition, dexterity, "
                        "inertial, power, iF, iM, iI or stiffness (default closure)");
  workspace->add_option("--rect", a->rect,
                        "xmin,xmax,ymin,ymax (default: the robot's workspace box)");
  workspace->add_option("--circle", a->circle, "cx,cy,radius instead of a rectangle");
  workspace->add_option("--points", a->points, "samples per axis (default 101)");
  workspace->add_option("--base", a->base, "values of the other pose coordinates (default: home)");
  workspace->add_option("--sweep", a->sweep,
                        "NAME,lo,hi,samples: sweep a pose coordinate at every point (angles in "
                        "deg), e.g. theta,-30,30,13");
  workspace->add_option("--reduce", a->reduce,
                        "worst (every swept pose), best (some swept pose) or mean; default worst");
  workspace->add_option("--f-min", a->f_min,
                        "lower tension bound of every cable (N; default: the model's)");
  workspace->add_option("--f-max", a->f_max,
                        "upper tension bound of every cable (N; default: the model's)");
  workspace->add_option("--wrench", a->wrench,
                        "wrench the cables exert for feasible, tension and capacity (default 0)");
  workspace->add_option("--box", a->box, "half-widths of the required wrench box for capacity");
  workspace->add_option("--area-above", a->above,
                        "report the area where the index >= this value and draw that contour");
  workspace->add_option("--out", a->out, "write OUT.csv, OUT.png and OUT.svg");
  workspace->add_flag("--quiet", a->quiet, "no progress on stderr");
  workspace->add_flag(
      "--mpi", a->mpi,
      "split the grid across the ranks of mpirun, one thread each (rank 0 reports)");
  workspace->callback([ra, a, &rc] {
    const MpiSession mpi(a->mpi);
    rc = mpi.run([&] { return cmdWorkspace(*ra, *a); });
  });
  struct CompareArgs {
    std::vector<std::string> robots;
    bool json = false, mpi = false, quiet = false;
    int points = 500, map_points = 201;
    std::string maps, orientations;
  };
  auto c = std::make_shared<CompareArgs>();
  auto* compare =
      app.add_subcommand("compare", "the indices of thesis 2.5 (Table 2.1) for planar robots");
  compare->add_option("ROBOTS", c->robots, "robots to compare (built-in names or .yaml paths)")
      ->required();
  compare->add_flag("--json", c->json, "print one JSON document");
  compare->add_option("--points", c->points,
                      "grid points per side of the layout's square (default 500)");
  compare->add_option("--maps", c->maps,
                      "write the maps of Figs 2.6-2.11 (PNG, SVG, CSV) into this folder");
  compare->add_option("--orientations", c->orientations,
                      "theta_e of the maps in deg (default -30,0,30)");
  compare->add_option("--map-points", c->map_points,
                      "grid points per side of the maps (default 201)");
  compare->add_flag("--quiet", c->quiet, "no progress on stderr");
  compare->add_flag(
      "--mpi", c->mpi,
      "split every grid across the ranks of mpirun, one thread each (rank 0 reports)");
  compare->callback([c, &rc] {
    const MpiSession mpi(c->mpi);
    rc = mpi.run([&] {
      return cmdCompare(c->robots, c->points, c->json, c->maps, c->orientations, c->map_points,
                        c->mpi, c->quiet);
    });
  });
}

}  // namespace cablekit::cli
