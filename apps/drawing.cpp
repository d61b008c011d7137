#include "drawing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "cablekit/error.hpp"
#include "cablekit/kinematics/inverse.hpp"
#include "common.hpp"
#include "format.hpp"
#include "plot.hpp"

namespace cablekit::cli {
namespace {

using Polyline = std::vector<Vec3>;

/// What one drawing shows, in frame coordinates (m).
struct Scene {
  std::vector<Polyline> frame, guides, pulleys, platform;
  std::vector<std::array<Vec3, 2>> cables;  ///< From the exit to the attachment.
  std::vector<Vec3> exits, blocks, attachments;
  CableVector tensions;
};

/// A circle of radius r about c in the plane normal to axis, starting toward ref.
Polyline circle(const Vec3& c, double r, const Vec3& axis, const Vec3& ref) {
  const Vec3 n = axis.normalized();
  Vec3 e1 = ref - ref.dot(n) * n;
  e1 = e1.norm() > 1e-12 ? e1.normalized() : Vec3(n.unitOrthogonal());
  const Vec3 e2 = n.cross(e1);
  Polyline p;
  for (int i = 0; i <= 48; ++i) {
    const double phi = 2 * std::numbers::pi * i / 48;
    p.push_back(c + r * (std::cos(phi) * e1 + std::sin(phi) * e2));
  }
  return p;
}

/// The guide's travel from its lowest to its highest coordinate, shifted by `offset`.
Polyline travel(const Guide& g, const Vec3& offset) {
  Polyline p;
  const int steps = g.type == Guide::Type::Line ? 1 : 48;
  for (int k = 0; k <= steps; ++k)
    p.push_back(g.position(g.min + (g.max - g.min) * k / steps) + offset);
  return p;
}

/// The box around every place a cable can leave the frame (fixed exits, the blocks' travel):
/// a rectangle for a planar robot, the twelve edges of a box for a spatial one.
std::vector<Polyline> frameBox(const RobotModel& m) {
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const Cable& c : m.cables()) {
    const Polyline p =
        c.exit.block < 0
            ? Polyline{c.exit.point}
            : travel(m.blocks()[static_cast<size_t>(c.exit.block)].guide, c.exit.point);
    for (const Vec3& q : p) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  auto at = [&](int i, int j, int k) {
    return Vec3(i ? hi.x() : lo.x(), j ? hi.y() : lo.y(), k ? hi.z() : lo.z());
  };
  if (isPlanar(m.motion()) || hi.z() - lo.z() < 1e-9)
    return {{at(0, 0, 0), at(1, 0, 0), at(1, 1, 0), at(0, 1, 0), at(0, 0, 0)}};
  std::vector<Polyline> edges;
  for (int k = 0; k < 2; ++k)  // bottom and top, then the four uprights
    edges.push_back({at(0, 0, k), at(1, 0, k), at(1, 1, k), at(0, 1, k), at(0, 0, k)});
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) edges.push_back({at(i, j, 0), at(i, j, 1)});
  return edges;
}

Scene scene(const RobotModel& m, const RobotState& s) {
  KinematicsData d(m);
  if (const KinematicsStatus st = inverseKinematics(m, s.pose, s.blocks, d, kStructure);
      st != KinematicsStatus::Ok)
    throw Error(fmt::format("drawing: robot '{}' at pose ({}): {}", m.name(), poseText(m, s.pose),
                            toString(st)));
  Scene sc;
  sc.frame = frameBox(m);
  sc.tensions = s.tensions;
  for (int b = 0; b < m.numBlocks(); ++b) {
    const Guide& g = m.blocks()[static_cast<size_t>(b)].guide;
    sc.guides.push_back(travel(g, Vec3::Zero()));
    sc.blocks.push_back(g.position(s.blocks[b]));
  }
  Vec3 o = Vec3::Zero();  // the platform's reference point
  for (int c = 0; c < std::min(translationDof(m.motion()), 3); ++c) o[c] = s.pose[c];
  const Mat3& R = d.rotation;
  std::vector<Vec3> corners;  // distinct attachment points, platform frame
  for (int i = 0; i < m.numCables(); ++i) {
    const Cable& c = m.cable(i);
    Vec3 centre = c.exit.point;
    if (c.exit.block >= 0) centre += sc.blocks[static_cast<size_t>(c.exit.block)];
    if (c.exit.type == FrameExit::Type::Pulley && c.exit.radius > 0)
      sc.pulleys.push_back(circle(centre, c.exit.radius, c.exit.axis, c.exit.reference));
    sc.exits.push_back(d.exit_point.col(i));
    sc.attachments.push_back(d.attach_point.col(i));
    sc.cables.push_back({d.exit_point.col(i), d.attach_point.col(i)});
    const Vec3& a = c.attachment.point;
    if (c.attachment.type == Attachment::Type::Circle)
      sc.platform.push_back(
          circle(o + R * a, c.attachment.radius, R * Vec3::UnitZ(), R * Vec3::UnitX()));
    if (std::none_of(corners.begin(), corners.end(),
                     [&](const Vec3& q) { return (q - a).norm() < 1e-9; }))
      corners.push_back(a);
  }
  if (isPlanar(m.motion()) && corners.size() >= 3) {  // the plate: its corners in angular order
    Vec3 mid = Vec3::Zero();
    for (const Vec3& q : corners) mid += q / static_cast<double>(corners.size());
    std::sort(corners.begin(), corners.end(), [&](const Vec3& p, const Vec3& q) {
      return std::atan2(p.y() - mid.y(), p.x() - mid.x()) <
             std::atan2(q.y() - mid.y(), q.x() - mid.x());
    });
    Polyline plate;
    for (const Vec3& q : corners) plate.push_back(o + R * q);
    plate.push_back(plate.front());
    sc.platform.push_back(plate);
  } else {  // spatial: spokes from the reference point to the attachments
    for (const Vec3& q : corners) sc.platform.push_back({o, o + R * q});
  }
  return sc;
}

/// The box (mm) around everything the scenes show, padded by 8 % of the largest extent.
std::array<std::array<double, 2>, 3> bounds(const std::vector<Scene>& scenes) {
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  auto add = [&](const Vec3& p) { lo = lo.cwiseMin(p), hi = hi.cwiseMax(p); };
  for (const Scene& sc : scenes) {
    for (const auto* set : {&sc.frame, &sc.guides, &sc.pulleys, &sc.platform})
      for (const Polyline& l : *set)
        for (const Vec3& p : l) add(p);
    for (const Vec3& p : sc.attachments) add(p);
  }
  const double pad = 0.08 * std::max((hi - lo).maxCoeff(), 0.01);
  std::array<std::array<double, 2>, 3> b;
  for (int c = 0; c < 3; ++c)
    b[static_cast<size_t>(c)] = {(lo[c] - pad) * 1e3, (hi[c] + pad) * 1e3};
  return b;
}

/// The scene as gnuplot datablocks ($frame ... $blocks), points in mm, tension in column 4.
std::string datablocks(const Scene& sc) {
  std::ostringstream o;
  auto point = [&](const Vec3& p, double f) {
    o << fmt::format("{:.6g} {:.6g} {:.6g} {:.6g}\n", p.x() * 1e3, p.y() * 1e3, p.z() * 1e3, f);
  };
  auto lines = [&](const char* name, const std::vector<Polyline>& set) {
    o << '$' << name << " << EOD\n";
    for (const Polyline& l : set) {
      for (const Vec3& p : l) point(p, 0);
      o << '\n';
    }
    o << "EOD\n";
  };
  auto points = [&](const char* name, const std::vector<Vec3>& set) {
    o << '$' << name << " << EOD\n";
    for (const Vec3& p : set) point(p, 0);
    o << "EOD\n";
  };
  lines("frame", sc.frame), lines("guides", sc.guides), lines("pulleys", sc.pulleys);
  lines("platform", sc.platform);
  o << "$cables << EOD\n";
  for (size_t i = 0; i < sc.cables.size(); ++i) {
    const double f = sc.tensions.size() > 0 ? sc.tensions[static_cast<Eigen::Index>(i)] : 0.0;
    point(sc.cables[i][0], f), point(sc.cables[i][1], f);
    o << '\n';
  }
  o << "EOD\n";
  points("exits", sc.exits), points("attachments", sc.attachments), points("blocks", sc.blocks);
  return o.str();
}

/// A plot (2-D, columns a:b) or splot (3-D) command of the scene's datablocks, with legend titles
/// when `key` (and without the elements the robot does not have).
std::string plotCommand(const Scene& sc, int a, int b, bool three, bool key) {
  const std::string cols = three ? std::string("1:2:3") : fmt::format("{}:{}", a + 1, b + 1);
  const bool coloured = sc.tensions.size() > 0;
  std::vector<std::string> parts;
  auto add = [&](bool present, const std::string& data, const std::string& style,
                 const std::string& title, const std::string& using_ = "") {
    if (!present) return;
    parts.push_back(fmt::format("{} using {} {} {}", data, using_.empty() ? cols : using_, style,
                                key ? "title " + gnuplotQuoted(title) : std::string("notitle")));
  };
  add(true, "$frame", "with lines lc rgb '#888888' dt 3 lw 1", "frame (box of the exits)");
  add(!sc.guides.empty(), "$guides", "with lines lc rgb '#c8c8c8' lw 7", "guides");
  add(!sc.pulleys.empty(), "$pulleys", "with lines lc rgb '#333333' lw 1.5", "pulleys");
  add(true, "$cables",
      coloured ? "with lines lw 2.5 lc palette" : "with lines lw 2.5 lc rgb '#1f4e9c'",
      coloured ? "cables (colour: tension)" : "cables", coloured ? cols + ":4" : "");
  add(true, "$platform", "with lines lc rgb '#2e8b57' lw 2.5", "platform");
  add(true, "$attachments", "with points pt 7 ps 0.9 lc rgb '#2e8b57'", "attachments");
  add(true, "$exits", "with points pt 7 ps 1.1 lc rgb 'black'", "cable exits");
  add(!sc.blocks.empty(), "$blocks", "with points pt 5 ps 2 lc rgb '#d35400'", "blocks");
  std::string cmd = three ? "splot " : "plot ";
  for (size_t i = 0; i < parts.size(); ++i) cmd += (i ? ", " : "") + parts[i];
  return cmd + "\n";
}

/// The gnuplot commands drawing one scene on the fixed box `b` (mm).
std::string sceneScript(const RobotModel& m, const Scene& sc,
                        const std::array<std::array<double, 2>, 3>& b, const std::string& title) {
  std::ostringstream s;
  s << datablocks(sc) << "unset label\n";
  const auto names = poseCoordinateNames(m.motion());
  auto range = [&](char axis, size_t c, double span) {
    const double mid = 0.5 * (b[c][0] + b[c][1]);
    return fmt::format("set {}range [{:.6g}:{:.6g}]\n", axis, mid - span / 2, mid + span / 2);
  };
  if (isPlanar(m.motion())) {
    s << "set title " << gnuplotQuoted(title) << " noenhanced\nset size ratio -1\nset bmargin 7\n"
      << "set key below horizontal maxrows 2 box opaque font ',9'\n"
      << "set xlabel 'x [mm]'\nset ylabel 'y [mm]'\n"
      << range('x', 0, b[0][1] - b[0][0]) << range('y', 1, b[1][1] - b[1][0]);
    for (size_t i = 0; i < sc.exits.size(); ++i)
      s << insideLabel(static_cast<int>(i) + 1, m.cable(static_cast<int>(i)).name,
                       sc.exits[i].x() * 1e3, sc.exits[i].y() * 1e3,
                       {b[0][0], b[0][1], b[1][0], b[1][1]});
    s << plotCommand(sc, 0, 1, false, true);
    return s.str();
  }
  // Spatial: a 3-D view (top left), then x-y, x-z and y-z on one scale.
  double span = 0;
  for (size_t c = 0; c < 3; ++c) span = std::max(span, b[c][1] - b[c][0]);
  s << "set multiplot layout 2,2 title " << gnuplotQuoted(title) << " noenhanced\n"
    << "set size noratio\nset view 62,32\nset view equal xyz\nset xyplane 0\n"
    << "set key at screen 0.01,0.97 left top vertical maxrows auto box opaque font ',8'\n"
    << "set colorbox user origin screen 0.455,0.56 size screen 0.015,0.34\n"
    << "set xlabel 'x [mm]'\nset ylabel 'y [mm]'\nset zlabel 'z [mm]' rotate parallel\n"
    << range('x', 0, b[0][1] - b[0][0]) << range('y', 1, b[1][1] - b[1][0])
    << range('z', 2, b[2][1] - b[2][0]);
  for (size_t i = 0; i < sc.exits.size(); ++i)
    s << fmt::format(
        "set label {} {} at {:.6g},{:.6g},{:.6g} offset 0.5,0.5 front font ',8' "
        "noenhanced\n",
        i + 1, gnuplotQuoted(m.cable(static_cast<int>(i)).name), sc.exits[i].x() * 1e3,
        sc.exits[i].y() * 1e3, sc.exits[i].z() * 1e3);
  s << plotCommand(sc, 0, 1, true, true) << "unset label\nunset colorbox\nset key off\n"
    << "set size ratio -1\n";
  const int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (const auto& p : pairs) {
    const auto a = static_cast<size_t>(p[0]), c = static_cast<size_t>(p[1]);
    s << "set xlabel " << gnuplotQuoted(names[a] + " [mm]") << "\nset ylabel "
      << gnuplotQuoted(names[c] + " [mm]") << "\n"
      << range('x', a, span) << range('y', c, span) << plotCommand(sc, p[0], p[1], false, false);
  }
  s << "unset multiplot\nset colorbox\n";
  return s.str();
}

/// Settings every drawing shares: the tension palette and its range (the cables' limits).
std::string header(const RobotModel& m, bool coloured) {
  std::string h =
      "set grid lc rgb '#dddddd' lw 0.5\nset style textbox opaque noborder margins 1,1\n";
  if (coloured) {
    double lo = 1e300, hi = -1e300;
    for (const Cable& c : m.cables()) lo = std::min(lo, c.f_min), hi = std::max(hi, c.f_max);
    h += "set palette defined (0 '#313695', 0.25 '#74add1', 0.5 '#ffffbf', 0.75 '#f46d43', 1 "
         "'#a50026')\n" +
         fmt::format("set cbrange [{:.6g}:{:.6g}]\nset cblabel 'cable tension [N]'\n", lo, hi);
  }
  return h;
}

}  // namespace

void drawRobot(const RobotModel& model, const RobotState& s, const std::string& title,
               const std::string& stem) {
  const Scene sc = scene(model, s);
  const std::string gp = stem + ".gp";
  {
    std::ofstream out(gp);
    if (!out) throw Error("drawing: cannot write " + gp);
    out << header(model, s.tensions.size() > 0) << sceneScript(model, sc, bounds({sc}), title);
  }
  const bool planar = isPlanar(model.motion());
  renderGnuplot("drawing", gp, stem, planar ? 1000 : 1300, planar ? 800 : 1100, {});
}

Animation recordAnimation(const RobotModel& model, const SessionRecord& rec, double fps,
                          int max_frames) {
  Animation a;
  const RecordChannel *t = rec.channel("t"), *x = rec.channel("simulated"),
                      *f = rec.channel("tension"), *b = rec.channel("block");
  if (rec.rows() == 0 || t == nullptr || x == nullptr) return a;
  const double t0 = rec.at(0, *t, 0), span = rec.at(rec.rows() - 1, *t, 0) - t0;
  // The spacing in whole hundredths (GIF delays), at least 1/fps, so that it plays in real time.
  a.delay_cs = std::max(static_cast<int>(std::ceil(100.0 / fps - 1e-9)),
                        static_cast<int>(std::ceil(100.0 * span / std::max(max_frames - 1, 1))));
  const double step = a.delay_cs / 100.0;
  const int n = std::min(max_frames, static_cast<int>(std::floor(span / step + 0.5)) + 1);
  long k = 0;
  for (int i = 0; i < n; ++i) {  // the row nearest each frame's time
    const double ti = t0 + i * step;
    while (k + 1 < rec.rows() &&
           std::abs(rec.at(k + 1, *t, 0) - ti) <= std::abs(rec.at(k, *t, 0) - ti))
      ++k;
    RobotState s;
    s.t = rec.at(k, *t, 0);
    s.pose = rec.pose(k, *x);
    s.blocks = model.homeBlocks();
    if (b != nullptr)
      for (int j = 0; j < std::min(b->width(), model.numBlocks()); ++j)
        s.blocks[j] = rec.at(k, *b, j);
    if (f != nullptr && f->width() == model.numCables()) {
      s.tensions.resize(model.numCables());
      for (int j = 0; j < model.numCables(); ++j) s.tensions[j] = rec.at(k, *f, j);
    }
    a.frames.push_back(std::move(s));
  }
  return a;
}

void animateRobot(const RobotModel& model, const Animation& a, const std::string& title,
                  const std::string& stem) {
  if (a.frames.empty()) throw Error("animation: no frame to draw; no " + stem + ".gif written");
  std::vector<Scene> scenes;
  for (const RobotState& s : a.frames) scenes.push_back(scene(model, s));
  const auto box = bounds(scenes);  // fixed axes: the robot moves, not the view
  const std::string gp = stem + ".gp";
  {
    std::ofstream out(gp);
    if (!out) throw Error("animation: cannot write " + gp);
    out << header(model, a.frames.front().tensions.size() > 0);
    for (size_t i = 0; i < scenes.size(); ++i)
      out << sceneScript(model, scenes[i], box,
                         fmt::format("{}, t = {} s", title, num(a.frames[i].t, 3)));
  }
  const bool planar = isPlanar(model.motion());
  runGnuplot("animation", gp,
             {{fmt::format("set terminal gif animate delay {} loop 0 optimize size {},{}",
                           a.delay_cs, planar ? 800 : 1000, planar ? 640 : 860),
               stem + ".gif"}},
             {});
}

}  // namespace cablekit::cli
