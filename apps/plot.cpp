#include "plot.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "cablekit/error.hpp"

namespace cablekit::cli {

namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

}  // namespace

void contourMap(const RobotModel& model, const GridResult& grid, int c, const std::string& stem,
                const MapOptions& o) {
  const GridSpec& g = grid.spec;
  if (g.dimensions() != 2) throw Error("contour map: needs a 2-D grid (rectangle or circle)");
  if (c < 0 || c >= grid.channels) throw Error(fmt::format("contour map: no channel {}", c));
  // Matrix data (gnuplot "nonuniform matrix" is not needed: the grid is uniform), mm on the axes.
  const std::string dat = stem + ".dat", gp = stem + ".gp", exits = stem + ".exits.dat";
  {
    std::ofstream out(dat);
    if (!out) throw Error("contour map: cannot write " + dat);
    for (int j = 0; j < g.points[1]; ++j) {
      for (int i = 0; i < g.points[0]; ++i) {
        const double v = grid.at(j * g.points[0] + i, c);
        out << g.coordinate(0, i) * 1e3 << ' ' << g.coordinate(1, j) * 1e3 << ' ';
        if (std::isfinite(v))
          out << fmt::format("{:.9g}", v);
        else
          out << "NaN";
        out << '\n';
      }
      out << '\n';
    }
    std::ofstream ex(exits);
    for (const Cable& cb : model.cables()) {
      Vec3 e = cb.exit.point;
      if (cb.exit.block >= 0) {
        const Block& b = model.blocks()[static_cast<size_t>(cb.exit.block)];
        e += b.guide.position(b.home);
      }
      ex << e.x() * 1e3 << ' ' << e.y() * 1e3 << ' ' << quoted(cb.name) << '\n';
    }
  }
  const bool angular =
      g.axes[0] >= translationDof(model.motion()) || g.axes[1] >= translationDof(model.motion());
  const auto names = poseCoordinateNames(model.motion());
  const std::string xl = names[static_cast<size_t>(g.axes[0])] + (angular ? "" : " [mm]");
  const std::string yl = names[static_cast<size_t>(g.axes[1])] + (angular ? "" : " [mm]");
  std::ofstream s(gp);
  // NaN (outside the region, index undefined) stays a number: image pixels are then left blank.
  s << "set size ratio -1\nset key off\nset grid front lc rgb '#bbbbbb' lw 0.5\n"
    << "set xlabel " << quoted(xl) << "\nset ylabel " << quoted(yl) << "\n"
    << "set title " << quoted(o.title) << " noenhanced\n"
    << "set cblabel " << quoted(o.label) << " noenhanced\n"
    << "set palette defined (0 '#313695', 0.25 '#74add1', 0.5 '#ffffbf', 0.75 '#f46d43', 1 "
       "'#a50026')\n"
    << "set contour base\nset cntrparam levels "
    << (o.levels.empty() ? fmt::format("auto {}", o.contours)
                         : fmt::format("discrete {}", fmt::join(o.levels, ",")))
    << "\nset cntrlabel onecolor font ',8' start 5 interval 40\n"
    << "unset surface\nset view map\n"
    << "set table " << quoted(stem + ".contours.dat") << "\nsplot " << quoted(dat)
    << " using 1:2:3 with lines\nunset table\n"
    << "unset contour\n";
  if (o.reference_radius > 0)
    s << "set object 1 circle at " << o.reference_centre[0] * 1e3 << ","
      << o.reference_centre[1] * 1e3 << " size " << o.reference_radius * 1e3
      << " front fs empty border lc rgb 'black' dt 2 lw 1.5\n";
  if (o.rectangle[0] < o.rectangle[1])
    s << "set object 2 rectangle from " << o.rectangle[0] * 1e3 << "," << o.rectangle[2] * 1e3
      << " to " << o.rectangle[1] * 1e3 << "," << o.rectangle[3] * 1e3
      << " front fs empty border lc rgb 'black' dt 3 lw 1.2\n";
  s << "set xrange [" << g.coordinate(0, 0) * 1e3 << ":" << g.coordinate(0, g.points[0] - 1) * 1e3
    << "]\n"
    << "set yrange [" << g.coordinate(1, 0) * 1e3 << ":" << g.coordinate(1, g.points[1] - 1) * 1e3
    << "]\n"
    << "set offsets 0,0,0,0\n"
    << "plot " << quoted(dat) << " using 1:2:3 with image, " << quoted(stem + ".contours.dat")
    << " using 1:2 with lines lc rgb 'black' lw 1, " << quoted(stem + ".contours.dat")
    << " using 1:2:3 every 60 with labels font ',7' textcolor rgb 'black', " << quoted(exits)
    << " using 1:2 with points pt 7 ps 1.2 lc rgb 'black', " << quoted(exits)
    << " using 1:2:3 with labels offset 1.2,0.8 font ',8' noenhanced\n";
  // Both outputs from one script.
  s.close();
  const std::string cmd = fmt::format(
      "gnuplot -e {} {} && gnuplot -e {} {}",
      quoted("set terminal pngcairo size 900,800 font 'Sans,11'; set output '" + stem + ".png'"),
      quoted(gp),
      quoted("set terminal svg size 900,800 font 'Sans,11'; set output '" + stem + ".svg'"),
      quoted(gp));
  const int rc = std::system((cmd + " 2>" + quoted(stem + ".gnuplot.log")).c_str());
  if (rc != 0)
    throw Error(fmt::format(
        "contour map: gnuplot failed (exit {}); see {}.gnuplot.log (is gnuplot installed? "
        "scripts/install-deps.sh installs it)",
        rc, stem));
}

}  // namespace cablekit::cli
