// The Python module `cablekit` (docs/python.md). Arrays cross the boundary without copies where it
// matters: inputs are read from contiguous float64 arrays into the library's fixed-capacity Eigen
// vectors (at most 12 values, no heap), results are numpy views into the objects that hold them.
// Sizes are checked here, before Eigen sees them: resizing a fixed-capacity type beyond its
// capacity is undefined behaviour, so no pybind11 Eigen caster touches those types.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "cablekit/cablekit.hpp"
#include "cablekit_json/results.hpp"

namespace py = pybind11;
using namespace cablekit;
using namespace pybind11::literals;

namespace {

using InArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Reads a 1-D array of exactly n values (n <= capacity) into a fixed-capacity vector.
template <class V>
V readVector(const InArray& a, Eigen::Index n, const char* what) {
  if (a.ndim() != 1 || a.shape(0) != n) {
    std::string shape;
    for (py::ssize_t k = 0; k < a.ndim(); ++k)
      shape += (k ? ", " : "") + std::to_string(a.shape(k));
    throw py::value_error(std::string(what) + ": expected a 1-D array of " + std::to_string(n) +
                          " values, got shape (" + shape + ")");
  }
  if (n > V::MaxRowsAtCompileTime)
    throw py::value_error(std::string(what) + ": at most " +
                          std::to_string(V::MaxRowsAtCompileTime) + " values");
  V v(n);
  const double* p = a.data();
  for (Eigen::Index i = 0; i < n; ++i) v[i] = p[i];
  return v;
}

// Reads a 2-D array (rows x cols, within the capacity of M) into a fixed-capacity matrix.
template <class M>
M readMatrix(const InArray& a, const char* what) {
  if (a.ndim() != 2) throw py::value_error(std::string(what) + ": expected a 2-D array");
  const auto r = a.shape(0), c = a.shape(1);
  if (r < 1 || c < 1 || r > M::MaxRowsAtCompileTime || c > M::MaxColsAtCompileTime)
    throw py::value_error(std::string(what) + ": shape (" + std::to_string(r) + ", " +
                          std::to_string(c) + ") exceeds (" +
                          std::to_string(M::MaxRowsAtCompileTime) + ", " +
                          std::to_string(M::MaxColsAtCompileTime) + ")");
  M m(r, c);
  const double* p = a.data();
  for (py::ssize_t i = 0; i < r; ++i)
    for (py::ssize_t j = 0; j < c; ++j) m(i, j) = p[i * c + j];
  return m;
}

// A read-only numpy view of n doubles owned by base.
py::array vectorView(const double* p, Eigen::Index n, py::handle base) {
  py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(n)},
              {static_cast<py::ssize_t>(sizeof(double))}, p, base);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// A read-only numpy view of a column-major Eigen matrix whose leading dimension is its row count
// (how Eigen stores dynamic sizes within a fixed capacity).
template <class M>
py::array matrixView(const M& m, py::handle base) {
  static_assert(!(M::Flags & Eigen::RowMajorBit));
  const auto s = static_cast<py::ssize_t>(sizeof(double));
  py::array a(py::dtype::of<double>(),
              {static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())},
              {s, s * static_cast<py::ssize_t>(m.rows())}, m.data(), base);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// A new array holding a copy (for results that are not kept by an object).
template <class V>
py::array_t<double> copyVector(const V& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) a.mutable_data()[i] = v[i];
  return a;
}

template <class M>
py::array_t<double> copyMatrix(const M& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto w = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) w(i, j) = m(i, j);
  return a;
}

// A vector<double> moved into a numpy array of the given shape, without a copy.
py::array_t<double> ownedArray(std::vector<double>&& v, std::vector<py::ssize_t> shape) {
  auto* heap = new std::vector<double>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  return py::array_t<double>(shape, heap->data(), owner);
}

using RobotPtr = std::shared_ptr<RobotModel>;

RobotPtr robotFromDict(const py::dict& d) {
  // JSON is YAML: the dict goes through the same loader, with the same messages.
  const std::string text =
      py::module_::import("json").attr("dumps")(d, "indent"_a = 1).cast<std::string>();
  return std::make_shared<RobotModel>(loadRobotFromString(text, "<dict>"));
}

// The state of one inverse kinematics call: owns KinematicsData; its arrays are views.
struct Kinematics {
  explicit Kinematics(RobotPtr r) : robot(std::move(r)), data(*robot) {}
  RobotPtr robot;
  KinematicsData data;
  bool valid = false;
};

void checkIk(const RobotModel& r, KinematicsStatus st, const KinematicsData& d) {
  if (st == KinematicsStatus::Ok) return;
  throw Error(std::string("inverse kinematics: ") + toString(st) +
              (d.failed_cable >= 0 ? " for cable '" + r.cable(d.failed_cable).name + "'" : ""));
}

const Kinematics& validKin(const Kinematics& k) {
  if (!k.valid) throw Error("Kinematics: call ik(pose) first");
  return k;
}

struct TensionOutcome {
  MinimumNormResult r;
  std::string method;
};

// Short names of the statuses (toString gives the sentence, kept as `message`).
const char* statusName(TensionStatus s) {
  switch (s) {
    case TensionStatus::Ok:
      return "ok";
    case TensionStatus::Infeasible:
      return "infeasible";
    case TensionStatus::NotWrenchClosed:
      return "not_wrench_closed";
    case TensionStatus::RankDeficient:
      return "rank_deficient";
    case TensionStatus::WrongSize:
      return "wrong_size";
    case TensionStatus::NonFinite:
      return "non_finite";
    case TensionStatus::MaxIterations:
      return "max_iterations";
  }
  return "?";
}

const char* statusName(ClosureStatus s) {
  switch (s) {
    case ClosureStatus::Closed:
      return "closed";
    case ClosureStatus::TooFewCables:
      return "too_few_cables";
    case ClosureStatus::RankDeficient:
      return "rank_deficient";
    case ClosureStatus::NoPositiveNullVector:
      return "no_positive_null_vector";
  }
  return "?";
}

// Solves a tension distribution by name into out (no allocation beyond the call's arguments).
void solveTensions(const std::string& method, const StructureMatrix& A, const Wrench& w,
                   const CableVector& fmin, const CableVector& fmax, const CableVector* fref,
                   TensionOutcome& out) {
  out.method = method;
  TensionOptions o;
  if (method == "minimum_norm") {
    minimumNormTensions(A, w, fmin, fmax, o, out.r);
  } else if (method == "nearest") {
    const CableVector ref = fref ? *fref : CableVector(0.5 * (fmin + fmax));
    nearestTensions(A, w, fmin, fmax, ref, o, out.r);
  } else if (method == "crpm") {
    crpmClosedFormTensions(A, w, fmin, fmax, out.r);
  } else if (method == "pott") {
    pottClosedFormTensions(A, w, fmin, fmax, out.r);
  } else if (method == "improved_pott") {
    improvedPottClosedFormTensions(A, w, fmin, fmax, out.r);
  } else if (method == "null_space") {
    NullSpaceResult n;
    nullSpaceTensions(A, w, fmin, fmax, LambdaChoice::MinimumNorm, n);
    static_cast<TensionResult&>(out.r) = n;
  } else {
    throw Error("tensions: unknown method '" + method +
                "' (minimum_norm, nearest, crpm, pott, improved_pott, null_space)");
  }
}

PoseIndexSettings indexSettings(const RobotModel& r, const std::optional<InArray>& wrench,
                                const std::optional<InArray>& box) {
  PoseIndexSettings s = poseIndexSettings(r);
  if (wrench) s.wrench = readVector<Wrench>(*wrench, r.dof(), "wrench");
  if (box) s.box = readVector<Wrench>(*box, r.dof(), "box");
  return s;
}

int coordinateIndex(const RobotModel& r, const std::string& name) {
  const auto names = poseCoordinateNames(r.motion());
  for (size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return static_cast<int>(k);
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw Error("no pose coordinate '" + name + "' (" + list + ")");
}

// The result of a workspace grid: values shaped (n_z,) n_y, n_x and the axes.
struct WorkspaceMap {
  py::array_t<double> values;
  std::vector<py::array_t<double>> axes;
  std::vector<std::string> axis_names;
  std::string index;
  double area_above(double threshold) const { return regionMeasure(grid, 0, threshold); }
  GridResult grid;
};

WorkspaceMap workspace(const RobotPtr& robot, const std::string& index,
                       std::optional<std::vector<double>> rect,
                       std::optional<std::vector<double>> box,
                       std::optional<std::vector<double>> circle, std::vector<int> points,
                       std::optional<std::vector<std::string>> axisNames,
                       std::optional<InArray> base, std::optional<py::dict> sweep,
                       const std::string& reduction, std::optional<InArray> wrench, int threads) {
  const RobotModel& r = *robot;
  GridSpec g;
  int given = (rect ? 1 : 0) + (box ? 1 : 0) + (circle ? 1 : 0);
  if (given != 1) throw Error("workspace: give exactly one of rect, box and circle");
  const int t = translationDof(r.motion());
  if (rect) {
    if (rect->size() != 4) throw Error("workspace: rect is (lo0, hi0, lo1, hi1)");
    g.shape = RegionShape::Rectangle;
    g.lo = {(*rect)[0], (*rect)[2], 0};
    g.hi = {(*rect)[1], (*rect)[3], 0};
  } else if (box) {
    if (box->size() != 6) throw Error("workspace: box is (lo0, hi0, lo1, hi1, lo2, hi2)");
    g.shape = RegionShape::Box;
    g.lo = {(*box)[0], (*box)[2], (*box)[4]};
    g.hi = {(*box)[1], (*box)[3], (*box)[5]};
  } else {
    if (circle->size() != 3) throw Error("workspace: circle is (centre0, centre1, radius)");
    g.shape = RegionShape::Circle;
    g.centre = {(*circle)[0], (*circle)[1]};
    g.radius = (*circle)[2];
  }
  const int dims = g.dimensions();
  if (dims == 3 && t < 3) throw Error("workspace: a box needs a spatial robot");
  if (axisNames) {
    if (static_cast<int>(axisNames->size()) != dims)
      throw Error("workspace: axes names one pose coordinate per grid dimension");
    for (int d = 0; d < dims; ++d)
      g.axes[static_cast<size_t>(d)] = coordinateIndex(r, (*axisNames)[static_cast<size_t>(d)]);
  } else {
    g.axes = {0, 1, 2};
  }
  if (static_cast<int>(points.size()) != dims)
    throw Error("workspace: points gives one sample count per grid dimension");
  for (int d = 0; d < 3; ++d)
    g.points[static_cast<size_t>(d)] = d < dims ? points[static_cast<size_t>(d)] : 1;
  if (base) g.base = readVector<Pose>(*base, r.dof(), "base");
  if (sweep) {
    int k = 0;
    for (auto item : *sweep) {
      if (k == 3) throw Error("workspace: at most three swept coordinates");
      const auto range = item.second.cast<std::vector<double>>();
      if (range.size() != 3) throw Error("workspace: sweep values are (lo, hi, points)");
      g.sweep.axes[static_cast<size_t>(k)] = coordinateIndex(r, item.first.cast<std::string>());
      g.sweep.lo[static_cast<size_t>(k)] = range[0];
      g.sweep.hi[static_cast<size_t>(k)] = range[1];
      g.sweep.points[static_cast<size_t>(k)] = static_cast<int>(range[2]);
      ++k;
    }
    if (reduction == "worst")
      g.sweep.reduction = SweepReduction::Worst;
    else if (reduction == "best")
      g.sweep.reduction = SweepReduction::Best;
    else if (reduction == "mean")
      g.sweep.reduction = SweepReduction::Mean;
    else
      throw Error("workspace: reduction is worst, best or mean, got '" + reduction + "'");
  }
  if (const std::string v = g.validate(r); !v.empty()) throw Error("workspace: " + v);
  const PoseIndex pi = poseIndex(index, indexSettings(r, wrench, std::nullopt));
  GridOptions o;
  o.threads = threads;
  GridResult res;
  {
    py::gil_scoped_release release;
    res = evaluateGrid(r, g, {pi.name}, pi.f, o);
  }
  WorkspaceMap m;
  m.index = pi.name;
  const auto names = poseCoordinateNames(r.motion());
  std::vector<py::ssize_t> shape;
  for (int d = dims - 1; d >= 0; --d) shape.push_back(g.points[static_cast<size_t>(d)]);
  for (int d = 0; d < dims; ++d) {
    py::array_t<double> ax(g.points[static_cast<size_t>(d)]);
    for (int i = 0; i < g.points[static_cast<size_t>(d)]; ++i)
      ax.mutable_data()[i] = g.coordinate(d, i);
    m.axes.push_back(ax);
    m.axis_names.push_back(names[static_cast<size_t>(g.axes[static_cast<size_t>(d)])]);
  }
  std::vector<double> vals = res.values;  // one channel: values[index]
  m.values = ownedArray(std::move(vals), shape);
  m.grid = std::move(res);
  return m;
}

py::dict evaluationDict(const TaskEvaluation& e) {
  py::dict d;
  d["objective"] = e.objective;
  d["weighted"] = e.weighted;
  d["c1"] = e.c1;
  d["c2"] = e.c2;
  d["c3"] = e.c3;
  d["tension_violations"] = e.tension_violations;
  d["angle_violations"] = e.angle_violations;
  d["frame_violations"] = e.frame_violations;
  d["kinematics_failures"] = e.kinematics_failures;
  d["min_tension"] = e.min_tension;
  d["max_tension"] = e.max_tension;
  d["min_angle"] = e.min_angle;
  d["condition_violations"] = e.condition_violations;
  return d;
}

Eigen::VectorXd toVectorXd(const InArray& a, Eigen::Index n, const char* what) {
  if (a.ndim() != 1 || a.shape(0) != n)
    throw py::value_error(std::string(what) + ": expected a 1-D array of " + std::to_string(n) +
                          " values");
  return Eigen::Map<const Eigen::VectorXd>(a.data(), n);
}

TaskEvaluator makeEvaluator(const DesignFamily& family, const std::string& exerciseArg,
                            std::optional<std::vector<double>> weights,
                            const std::vector<std::string>& conditions) {
  const FamilyTask& ft = family.task;
  const std::string exercise = !exerciseArg.empty() ? exerciseArg : ft.exercise;
  if (exercise.empty())
    throw Error("design task: family '" + family.name + "' names no exercise; give one");
  TaskOptions to;
  to.alpha_lim = ft.alpha_lim;
  to.weights = ft.weights;
  if (weights) {
    if (weights->size() != 3) throw Error("design task: weights are (beta1, beta2, beta3)");
    to.weights = {(*weights)[0], (*weights)[1], (*weights)[2]};
  }
  if (const std::string v = to.validate(); !v.empty()) throw Error("design task: " + v);
  to.conditions = ft.conditions;
  for (const auto& c : conditions)
    to.conditions.push_back(parseTaskCondition(c, family.base.motion));
  return TaskEvaluator(family, taskSamples(loadTrajectory(exercise)), to);
}

// ---------------------------------------------------------------------------------------------
// simulate: the library's simulateExercise (session/simulation.hpp), which `cablekit simulate`
// runs too: keyword arguments are the fields of SimulationOptions (SI units), the result the
// command's JSON document (cablekit_json) with the record as arrays.

/// Sets one SimulationOptions field from a keyword argument.
using Setter = void (*)(SimulationOptions&, const py::handle&);

template <auto Field>
void setField(SimulationOptions& o, const py::handle& v) {
  using T = std::remove_reference_t<decltype(o.*Field)>;
  if constexpr (std::is_same_v<T, std::optional<Vec2>>) {
    if (v.is_none()) {
      o.*Field = std::nullopt;
      return;
    }
    const auto xy = v.cast<std::vector<double>>();
    if (xy.size() != 2)
      throw Error("needs (x, y) in m, got " + std::to_string(xy.size()) + " numbers");
    o.*Field = Vec2(xy[0], xy[1]);
  } else if constexpr (std::is_same_v<T, BlockVector>) {
    const auto b = v.cast<std::vector<double>>();
    if (b.size() > static_cast<size_t>(kMaxCables))
      throw Error("takes at most " + std::to_string(kMaxCables) + " block coordinates, got " +
                  std::to_string(b.size()));
    o.*Field = Eigen::Map<const Eigen::VectorXd>(b.data(), static_cast<Eigen::Index>(b.size()));
  } else if constexpr (std::is_same_v<T, double>) {
    o.*Field = v.is_none() ? SimulationOptions::kUnset : v.cast<double>();
  } else {
    o.*Field = v.cast<T>();
  }
}

template <auto Field>
py::object getField(const SimulationOptions& o) {
  const auto& v = o.*Field;
  using T = std::decay_t<decltype(v)>;
  if constexpr (std::is_same_v<T, double>)
    return std::isnan(v) ? py::none() : py::object(py::float_(v));
  else if constexpr (std::is_same_v<T, std::optional<Vec2>>)
    return v ? py::object(py::make_tuple((*v)[0], (*v)[1])) : py::none();
  else if constexpr (std::is_same_v<T, BlockVector>)
    return py::tuple();
  else
    return py::cast(v);
}

/// A keyword of simulate(): its SimulationOptions field's name, setter and getter.
struct Keyword {
  const char* name;
  Setter set;
  py::object (*get)(const SimulationOptions&);
};

/// The keyword arguments of simulate(): every field of SimulationOptions but the spelling.
const std::vector<Keyword>& simulateKeywords() {
  using O = SimulationOptions;
#define CABLEKIT_KEYWORD(f)                    \
  Keyword {                                    \
#f, &setField < &O::f>, &getField < &O::f> \
  }
  static const std::vector<Keyword> k = {
      CABLEKIT_KEYWORD(controller),
      CABLEKIT_KEYWORD(physics_rate),
      CABLEKIT_KEYWORD(control_rate),
      CABLEKIT_KEYWORD(duration),
      CABLEKIT_KEYWORD(repeat),
      CABLEKIT_KEYWORD(tilt),
      CABLEKIT_KEYWORD(cable_damping),
      CABLEKIT_KEYWORD(friction),
      CABLEKIT_KEYWORD(check),
      CABLEKIT_KEYWORD(max_error),
      CABLEKIT_KEYWORD(max_angle_error),
      CABLEKIT_KEYWORD(blocks),
      CABLEKIT_KEYWORD(track_blocks),
      CABLEKIT_KEYWORD(hand),
      CABLEKIT_KEYWORD(hand_start),
      CABLEKIT_KEYWORD(hand_end),
      CABLEKIT_KEYWORD(hand_force),
      CABLEKIT_KEYWORD(hand_stiffness),
      CABLEKIT_KEYWORD(hand_damping),
      CABLEKIT_KEYWORD(feed_forward),
      CABLEKIT_KEYWORD(bandwidth),
      CABLEKIT_KEYWORD(torque_limit),
      CABLEKIT_KEYWORD(drive),
      CABLEKIT_KEYWORD(supply),
      CABLEKIT_KEYWORD(bridge_drop),
      CABLEKIT_KEYWORD(current_limit),
      CABLEKIT_KEYWORD(pwm_bits),
      CABLEKIT_KEYWORD(scaling),
      CABLEKIT_KEYWORD(gravity_compensation),
      CABLEKIT_KEYWORD(stiffness),
      CABLEKIT_KEYWORD(damping),
      CABLEKIT_KEYWORD(velocity_filter),
      CABLEKIT_KEYWORD(tension_lag),
      CABLEKIT_KEYWORD(f_min),
      CABLEKIT_KEYWORD(f_max),
      CABLEKIT_KEYWORD(wall_stiffness),
      CABLEKIT_KEYWORD(tunnel_time),
      CABLEKIT_KEYWORD(delay1),
      CABLEKIT_KEYWORD(delay2),
      CABLEKIT_KEYWORD(radius),
      CABLEKIT_KEYWORD(start),
      CABLEKIT_KEYWORD(target),
      CABLEKIT_KEYWORD(wall_angle),
  };
#undef CABLEKIT_KEYWORD
  return k;
}

SimulationOptions simulateOptions(const py::kwargs& kw) {
  SimulationOptions o;
  for (const auto& [key, value] : kw) {
    const auto name = key.cast<std::string>();
    const auto& k = simulateKeywords();
    const auto it =
        std::find_if(k.begin(), k.end(), [&](const Keyword& e) { return name == e.name; });
    if (it == k.end()) throw py::type_error("simulate: unknown keyword argument '" + name + "'");
    try {
      it->set(o, value);
    } catch (const Error& e) {
      throw Error(name + ": " + e.what());
    } catch (const py::cast_error&) {
      throw py::type_error("simulate: " + name + ": wrong type (" +
                           py::str(py::type::of(value)).cast<std::string>() + ")");
    }
  }
  return o;
}

/// A record channel as an (rows, width) array, or (rows,) for a width of one.
py::array recordArray(const SessionRecord& rec, const char* channel, bool column) {
  const RecordChannel& c = *rec.channel(channel);
  const auto n = static_cast<py::ssize_t>(rec.rows()), m = static_cast<py::ssize_t>(c.width());
  std::vector<double> v;
  v.reserve(static_cast<size_t>(n * m));
  for (long k = 0; k < rec.rows(); ++k)
    for (int i = 0; i < c.width(); ++i) v.push_back(rec.at(k, c, i));
  if (column) return ownedArray(std::move(v), {n});
  return ownedArray(std::move(v), {n, m});
}

/// The default of every keyword of simulate() (None: unset).
py::dict simulationDefaults() {
  const SimulationOptions o;
  py::dict d;
  for (const Keyword& k : simulateKeywords()) d[k.name] = k.get(o);
  return d;
}

py::dict simulate(const RobotPtr& robot, const py::object& exercise, const py::kwargs& kw) {
  SimulationOptions o = simulateOptions(kw);
  std::shared_ptr<const Trajectory> traj;
  std::string name;
  if (py::isinstance<Trajectory>(exercise)) {
    traj = exercise.cast<std::shared_ptr<Trajectory>>();
    name = traj->info().name.empty() ? "<Trajectory>" : traj->info().name;
  } else if (py::isinstance<py::str>(exercise)) {
    name = exercise.cast<std::string>();
  } else if (exercise.is_none()) {
    name = defaultSimulationExercise(o.controller);
    if (name.empty()) throw Error("exercise: required for controller " + o.controller);
  } else {
    throw py::type_error("simulate: exercise must be a name, a file path or a Trajectory");
  }
  SimulationResult r;
  std::string doc;
  {
    py::gil_scoped_release release;
    if (!traj) traj = std::make_shared<Trajectory>(loadSimulationExercise(name));
    r = simulateExercise(*robot, *traj, name, o);
    doc = toJson(*robot, o, r).dump();
  }
  py::dict d = py::module_::import("json").attr("loads")(doc);
  d["findings"] = d["verdict"]["findings"];
  d["notes"] = d["verdict"]["notes"];
  d["t"] = recordArray(r.record, "t", true);
  d["reference"] = recordArray(r.record, "reference", false);
  d["simulated"] = recordArray(r.record, "simulated", false);
  d["tension"] = recordArray(r.record, "tension", false);
  d["extra"] = recordArray(r.record, "extra", false);
  d["extra_columns"] = r.extra_columns;
  d["summary"] = r.summary;
  return d;
}

}  // namespace

PYBIND11_MODULE(cablekit, m) {
  m.doc() = "cablekit: cable-driven parallel robots (C++ library bindings, docs/python.md)";
  py::register_exception<Error>(m, "Error", PyExc_RuntimeError);

  m.def("robots", &builtinRobotNames, "Names of the built-in robots, sorted.");
  m.def("exercises", &builtinExerciseNames, "Names of the built-in exercises, sorted.");
  m.def("families", &builtinFamilyNames, "Names of the built-in design families, sorted.");
  m.def("index_names", &poseIndexNames, "Names of the pose indices in their documented order.");

  py::class_<RobotModel, RobotPtr>(m, "Robot", "An immutable cable robot. Build once, share.")
      .def(
          py::init([](const std::string& s) { return std::make_shared<RobotModel>(loadRobot(s)); }),
          "name_or_path"_a,
          "Loads ROBOT as a built-in name or, when it names an existing file or ends in .yaml, a "
          "path.")
      .def_static(
          "from_yaml",
          [](const std::string& yaml, const std::string& origin) {
            return std::make_shared<RobotModel>(loadRobotFromString(yaml, origin));
          },
          "yaml"_a, "origin"_a = "<string>",
          "Parses a robot from YAML text; `origin` names the file in error messages.")
      .def_static("from_dict", &robotFromDict, "robot"_a,
                  "A robot from a dict with the keys of a robot file (docs/robot-format.md).")
      .def_property_readonly("name", &RobotModel::name)
      .def_property_readonly("description", &RobotModel::description)
      .def_property_readonly(
          "motion", [](const RobotModel& r) { return std::string(shortName(r.motion())); },
          "Motion pattern: 2T, 1R2T, 3T, 2R3T or 3R3T.")
      .def_property_readonly("dof", &RobotModel::dof)
      .def_property_readonly("num_cables", &RobotModel::numCables)
      .def_property_readonly(
          "pose_coordinates", [](const RobotModel& r) { return poseCoordinateNames(r.motion()); },
          "Names of the pose coordinates, in order.")
      .def_property_readonly("cable_names",
                             [](const RobotModel& r) {
                               std::vector<std::string> n;
                               for (const Cable& c : r.cables()) n.push_back(c.name);
                               return n;
                             })
      .def_property_readonly("home", [](const RobotModel& r) { return copyVector(r.home()); })
      .def_property_readonly("workspace_min",
                             [](const RobotModel& r) { return copyVector(r.workspaceMin()); })
      .def_property_readonly("workspace_max",
                             [](const RobotModel& r) { return copyVector(r.workspaceMax()); })
      .def_property_readonly("f_min",
                             [](const RobotModel& r) {
                               CableVector v(r.numCables());
                               for (int i = 0; i < r.numCables(); ++i) v[i] = r.cable(i).f_min;
                               return copyVector(v);
                             })
      .def_property_readonly("f_max",
                             [](const RobotModel& r) {
                               CableVector v(r.numCables());
                               for (int i = 0; i < r.numCables(); ++i) v[i] = r.cable(i).f_max;
                               return copyVector(v);
                             })
      .def("yaml", &robotYaml,
           "A robot as YAML text in the format of docs/robot-format.md that loadRobot reads back.")
      .def(
          "inverse_kinematics",
          [](const RobotPtr& r, const InArray& pose) {
            KinematicsData d(*r);
            checkIk(
                *r,
                inverseKinematics(*r, readVector<Pose>(pose, r->dof(), "pose"), d, kLengthsOnly),
                d);
            return copyVector(d.length);
          },
          "pose"_a, "Cable lengths (m) at a pose (a new array; Kinematics.ik avoids the copy).")
      .def(
          "structure_matrix",
          [](const RobotPtr& r, const InArray& pose) {
            KinematicsData d(*r);
            checkIk(*r,
                    inverseKinematics(*r, readVector<Pose>(pose, r->dof(), "pose"), d, kStructure),
                    d);
            return copyMatrix(d.A);
          },
          "pose"_a, "Structure matrix A (DOF x cables), F = A f (thesis 2.1).")
      .def(
          "forward_kinematics",
          [](const RobotPtr& r, const InArray& lengths, std::optional<InArray> start, bool cold) {
            const CableVector l = readVector<CableVector>(lengths, r->numCables(), "lengths");
            const Pose x0 = start ? readVector<Pose>(*start, r->dof(), "start") : r->home();
            ForwardOptions o;
            o.cold_start = cold;
            ForwardWorkspace ws(*r);
            ForwardResult res;
            {
              py::gil_scoped_release release;
              forwardKinematics(*r, l, x0, o, ws, res);
            }
            return py::make_tuple(copyVector(res.pose), std::string(toString(res.status)),
                                  res.residual);
          },
          "lengths"_a, "start"_a = py::none(), "cold_start"_a = false,
          "Pose whose cable lengths match `lengths`: (pose, status, RMS residual in m).")
      .def(
          "index",
          [](const RobotPtr& r, const std::string& name, const InArray& pose,
             std::optional<InArray> wrench, std::optional<InArray> box) {
            const PoseIndex pi = poseIndex(name, indexSettings(*r, wrench, box));
            KinematicsData d(*r);
            const Pose x = readVector<Pose>(pose, r->dof(), "pose");
            if (inverseKinematics(*r, x, d) != KinematicsStatus::Ok)
              return std::numeric_limits<double>::quiet_NaN();
            double v = 0;
            pi.f(*r, x, d, &v);
            return v;
          },
          "name"_a, "pose"_a, "wrench"_a = py::none(), "box"_a = py::none(),
          "The pose index called name at a pose (NaN where undefined); index_names() lists them.")
      .def("workspace", &workspace, "index"_a, "rect"_a = py::none(), "box"_a = py::none(),
           "circle"_a = py::none(), "points"_a = std::vector<int>{101, 101}, "axes"_a = py::none(),
           "base"_a = py::none(), "sweep"_a = py::none(), "reduction"_a = "worst",
           "wrench"_a = py::none(), "threads"_a = 0,
           "A pose index over a grid (all cores, GIL released): a WorkspaceMap with the values "
           "and the grid's axes.");

  py::class_<WorkspaceMap>(m, "WorkspaceMap", "Values of a pose index over a grid, with its axes.")
      .def_readonly("values", &WorkspaceMap::values,
                    "Values shaped (n_y, n_x) or (n_z, n_y, n_x); NaN outside the region.")
      .def_readonly("axes", &WorkspaceMap::axes, "Sample coordinates along each grid axis.")
      .def_readonly("axis_names", &WorkspaceMap::axis_names)
      .def_readonly("index", &WorkspaceMap::index)
      .def("area_above", &WorkspaceMap::area_above, "threshold"_a,
           "Area (or volume) where the value is finite and >= threshold (trapezoidal rule).");

  py::class_<Kinematics>(m, "Kinematics",
                         "Scratch and results of inverse kinematics; one per thread. Its arrays "
                         "are read-only views, valid until the next ik call.")
      .def(py::init<RobotPtr>(), "robot"_a)
      .def(
          "ik",
          [](py::object self, const InArray& pose) {
            Kinematics& k = self.cast<Kinematics&>();
            const Pose x = readVector<Pose>(pose, k.robot->dof(), "pose");
            const KinematicsStatus st = inverseKinematics(*k.robot, x, k.data);
            k.valid = st == KinematicsStatus::Ok;
            checkIk(*k.robot, st, k.data);
            return vectorView(k.data.length.data(), k.data.length.size(), self);
          },
          "pose"_a,
          "Lengths, unit vectors, A and Jacobians at pose x; returns the lengths (a view).")
      .def_property_readonly("lengths",
                             [](py::object self) {
                               const Kinematics& k = validKin(self.cast<const Kinematics&>());
                               return vectorView(k.data.length.data(), k.data.length.size(), self);
                             })
      .def_property_readonly(
          "unit_vectors",
          [](py::object self) {
            const Kinematics& k = validKin(self.cast<const Kinematics&>());
            return matrixView(k.data.unit_vectors, self);
          },
          "u_i (3 x cables): from the platform attachment toward the frame exit.")
      .def_property_readonly(
          "structure_matrix",
          [](py::object self) {
            const Kinematics& k = validKin(self.cast<const Kinematics&>());
            return matrixView(k.data.A, self);
          },
          "Structure matrix (DOF x n): F = A f (thesis 2.1).")
      .def_property_readonly(
          "jacobian",
          [](py::object self) {
            const Kinematics& k = validKin(self.cast<const Kinematics&>());
            return matrixView(k.data.J, self);
          },
          "dl/dx with x the pose coordinates: J = -A^T S(x).");

  py::class_<TensionOutcome>(m, "TensionResult", "Result of a tension-distribution call.")
      .def(py::init<>())
      .def_property_readonly(
          "status", [](const TensionOutcome& t) { return std::string(statusName(t.r.status)); })
      .def_property_readonly(
          "message", [](const TensionOutcome& t) { return std::string(toString(t.r.status)); })
      .def_property_readonly("ok", [](const TensionOutcome& t) { return t.r.ok(); })
      .def_property_readonly(
          "f",
          [](py::object self) {
            const TensionOutcome& t = self.cast<const TensionOutcome&>();
            return vectorView(t.r.f.data(), t.r.f.size(), self);
          },
          "Tensions (N); well defined (finite, size n) on every status (a view).")
      .def_property_readonly("residual", [](const TensionOutcome& t) { return t.r.residual; })
      .def_property_readonly("iterations", [](const TensionOutcome& t) { return t.r.iterations; })
      .def_readonly("method", &TensionOutcome::method);

  m.def(
      "tensions",
      [](const InArray& A, const InArray& w, const InArray& fmin, const InArray& fmax,
         const std::string& method, std::optional<InArray> fref, TensionOutcome* out) {
        const StructureMatrix As = readMatrix<StructureMatrix>(A, "A");
        const Wrench ws = readVector<Wrench>(w, As.rows(), "w");
        const CableVector lo = readVector<CableVector>(fmin, As.cols(), "f_min");
        const CableVector hi = readVector<CableVector>(fmax, As.cols(), "f_max");
        CableVector ref;
        if (fref) ref = readVector<CableVector>(*fref, As.cols(), "f_ref");
        TensionOutcome local;
        TensionOutcome& o = out ? *out : local;
        solveTensions(method, As, ws, lo, hi, fref ? &ref : nullptr, o);
        return out ? py::cast(out, py::return_value_policy::reference) : py::cast(std::move(local));
      },
      "A"_a, "w"_a, "f_min"_a, "f_max"_a, "method"_a = "minimum_norm", "f_ref"_a = py::none(),
      "out"_a = nullptr,
      "Cable tensions f with A f = w and f_min <= f <= f_max by `method`: minimum_norm (exact, "
      "thesis (5.43)), nearest (to f_ref), crpm (5.44)-(5.45), pott, improved_pott, null_space "
      "(Ennaiem (7)-(8)). With out=TensionResult() the result is written there (no allocation).");

  m.def(
      "wrench_closure",
      [](const InArray& A) {
        const ClosureResult c = wrenchClosure(readMatrix<StructureMatrix>(A, "A"));
        return py::make_tuple(c.closed(), std::string(statusName(c.status)), c.rank);
      },
      "A"_a, "Wrench closure for any n: (closed, reason, rank of A).");

  py::class_<DesignFamily, std::shared_ptr<DesignFamily>>(
      m, "DesignFamily", "A design family: a base robot, fixed data, parameters, frame, edges.")
      .def(py::init([](const std::string& s) {
             return std::make_shared<DesignFamily>(loadDesignFamily(s));
           }),
           "name_or_path"_a, "Loads a built-in family name or, when it names a file, a path.")
      .def_readonly("name", &DesignFamily::name)
      .def_readonly("description", &DesignFamily::description)
      .def_property_readonly("parameters",
                             [](const DesignFamily& f) {
                               std::vector<std::string> n;
                               for (const auto& p : f.parameters) n.push_back(p.name);
                               return n;
                             })
      .def_property_readonly("lower",
                             [](const DesignFamily& f) { return copyVector(f.lowerBounds()); })
      .def_property_readonly("upper",
                             [](const DesignFamily& f) { return copyVector(f.upperBounds()); })
      .def_property_readonly("exercise", [](const DesignFamily& f) { return f.task.exercise; })
      .def(
          "robot",
          [](const DesignFamily& f, const InArray& p, const std::string& name) {
            return std::make_shared<RobotModel>(f.model(toVectorXd(p, f.size(), "p"), name));
          },
          "p"_a, "name"_a = "", "RobotModel of spec(p); named `name` (default: family + _design).")
      .def(
          "evaluate",
          [](const DesignFamily& f, const InArray& p, const std::string& exercise,
             std::optional<std::vector<double>> weights, std::vector<std::string> conditions) {
            const TaskEvaluator ev = makeEvaluator(f, exercise, weights, conditions);
            const Eigen::VectorXd x = toVectorXd(p, f.size(), "p");
            TaskEvaluation e;
            {
              py::gil_scoped_release release;
              e = ev.evaluate(x);
            }
            return evaluationDict(e);
          },
          "p"_a, "exercise"_a = "", "weights"_a = py::none(),
          "conditions"_a = std::vector<std::string>{},
          "F, C1-C3 and constraints of the design p along the exercise (Ennaiem (18)-(19)).");

  m.def(
      "design_task",
      [](const DesignFamily& f, const std::string& exercise, const std::string& algorithm,
         int population, int generations, unsigned seed, int threads,
         std::optional<std::vector<double>> weights, std::vector<std::string> conditions) {
        const TaskEvaluator ev = makeEvaluator(f, exercise, weights, conditions);
        TaskOptimizeOptions oo;
        oo.algorithm = parseTaskAlgorithm(algorithm);
        oo.population = population > 0 ? population : f.task.population;
        oo.generations = generations >= 0 ? generations : f.task.generations;
        oo.seed = seed;
        oo.threads = threads;
        oo.weights = ev.options().weights;
        oo.block = std::max(1, std::min(10, oo.generations));
        if (const std::string v = oo.validate(); !v.empty()) throw Error("design task: " + v);
        TaskOptimizeResult res;
        {
          py::gil_scoped_release release;
          res = optimizeTask(ev, oo);
        }
        py::dict d;
        d["best"] = copyVector(res.best);
        d["evaluation"] = evaluationDict(res.evaluation);
        d["population"] = copyMatrix(res.population);
        d["objectives"] = copyMatrix(res.objectives);
        d["front"] = res.front;
        d["generations"] = res.generations_done;
        py::list hist;
        for (const TaskProgress& p : res.history)
          hist.append(py::dict("generation"_a = p.generation, "evaluations"_a = p.evaluations,
                               "best"_a = p.best, "mean"_a = p.mean,
                               "feasible_fraction"_a = p.feasible_fraction,
                               "seconds"_a = p.seconds));
        d["history"] = hist;
        return d;
      },
      "family"_a, "exercise"_a = "", "algorithm"_a = "pso", "population"_a = 0,
      "generations"_a = -1, "seed"_a = 1u, "threads"_a = 0, "weights"_a = py::none(),
      "conditions"_a = std::vector<std::string>{},
      "Runs the algorithm on the task (F of (19), or (14) for NSGA-II), GIL released; the same "
      "seed gives the same result. Defaults from the family's task section.");

  py::class_<Trajectory, std::shared_ptr<Trajectory>>(
      m, "Trajectory", "A C2 piecewise-quintic trajectory (immutable, thread-safe evaluation).")
      .def(py::init([](const std::string& s) {
             return std::make_shared<Trajectory>(loadTrajectory(s));
           }),
           "name_or_path"_a, "A built-in exercise by name, or a CSV/YAML trajectory file.")
      .def_static(
          "from_samples",
          [](const std::string& motion, std::vector<double> times, const InArray& poses) {
            const auto mp = parseMotionPattern(motion);
            if (!mp) throw Error("Trajectory: unknown motion pattern '" + motion + "'");
            if (poses.ndim() != 2 || poses.shape(0) != static_cast<py::ssize_t>(times.size()) ||
                poses.shape(1) != dof(*mp))
              throw py::value_error("poses: expected shape (len(times), dof)");
            Eigen::MatrixXd q(dof(*mp), times.size());
            for (py::ssize_t j = 0; j < poses.shape(0); ++j)
              for (py::ssize_t i = 0; i < poses.shape(1); ++i)
                q(i, j) = poses.data()[j * poses.shape(1) + i];
            return std::make_shared<Trajectory>(*mp, std::move(times), std::move(q));
          },
          "motion"_a, "times"_a, "poses"_a,
          "From samples: times strictly increasing, poses (len(times), dof); derivatives by "
          "spline.")
      .def_property_readonly("name", [](const Trajectory& t) { return t.info().name; })
      .def_property_readonly("motion",
                             [](const Trajectory& t) { return std::string(shortName(t.motion())); })
      .def_property_readonly("duration", &Trajectory::duration)
      .def_property_readonly("times",
                             [](const Trajectory& t) {
                               return py::array_t<double>(
                                   static_cast<py::ssize_t>(t.times().size()), t.times().data());
                             })
      .def_property_readonly(
          "poses", [](const Trajectory& t) { return copyMatrix(t.poses().transpose()); },
          "Knot poses, one row per knot.")
      .def(
          "sample",
          [](const Trajectory& t, const InArray& times) {
            if (times.ndim() != 1) throw py::value_error("times: expected a 1-D array");
            const py::ssize_t n = times.shape(0);
            const int m = t.dof();
            py::array_t<double> pos({n, static_cast<py::ssize_t>(m)}),
                vel({n, static_cast<py::ssize_t>(m)}), acc({n, static_cast<py::ssize_t>(m)});
            double *p = pos.mutable_data(), *v = vel.mutable_data(), *a = acc.mutable_data();
            const double* tt = times.data();
            {
              py::gil_scoped_release release;
              TrajectoryState s;
              int hint = 0;
              for (py::ssize_t j = 0; j < n; ++j) {
                t.evaluate(tt[j], s, hint);
                for (int i = 0; i < m; ++i) {
                  p[j * m + i] = s.pose[i];
                  v[j * m + i] = s.velocity[i];
                  a[j * m + i] = s.acceleration[i];
                }
              }
            }
            return py::make_tuple(pos, vel, acc);
          },
          "times"_a, "Poses, velocities and accelerations at the times, one row per time.");

  m.def("simulation_defaults", &simulationDefaults,
        "The keyword arguments of simulate() and their defaults (None: unset, the controller's "
        "own default).");
  m.def("simulate", &simulate, "robot"_a, "exercise"_a = py::none(),
        "Follows an exercise (built-in name, file or Trajectory; None: the controller's default) "
        "with a controller (joint, force, tunnel, wall) on the simulated robot, as `cablekit "
        "simulate` does (the same library call); keyword arguments are the fields of "
        "SimulationOptions in SI units. Returns the command's JSON document as a dict, with the "
        "record as arrays (t, reference, simulated, tension, extra), findings and notes.");

  m.def(
      "import_caspr",
      [](const std::string& file, const std::string& cables, const std::string& set,
         const std::string& name) {
        const ImportedRobot im = importCaspr(file, {cables, set, name});
        return py::make_tuple(std::make_shared<RobotModel>(im.spec), im.notes);
      },
      "file"_a, "cables"_a = "", "cable_set"_a = "", "name"_a = "",
      "Reads a CASPR model (bodies + cables XML): (Robot, notes).");
  m.def(
      "import_wirex",
      [](const std::string& file, const std::string& name) {
        const ImportedRobot im = importWirex(file, name);
        return py::make_tuple(std::make_shared<RobotModel>(im.spec), im.notes);
      },
      "file"_a, "name"_a = "", "Reads a WireX robot file (.wcrfx): (Robot, notes).");

  // The C++ side of python/bench_python.py: the same calls timed in C++ in the same process.
  m.def(
      "_bench_cpp",
      [](const RobotPtr& r, const InArray& pose, const InArray& w, int n) {
        const Pose x = readVector<Pose>(pose, r->dof(), "pose");
        const Wrench ws = readVector<Wrench>(w, r->dof(), "w");
        KinematicsData d(*r);
        CableVector lo(r->numCables()), hi(r->numCables());
        for (int i = 0; i < r->numCables(); ++i) {
          lo[i] = r->cable(i).f_min;
          hi[i] = r->cable(i).f_max;
        }
        py::gil_scoped_release release;
        using clk = std::chrono::steady_clock;
        double sink = 0;
        auto t0 = clk::now();
        for (int k = 0; k < n; ++k) {
          inverseKinematics(*r, x, d);
          sink += d.length[0];
        }
        auto t1 = clk::now();
        inverseKinematics(*r, x, d);
        TensionOutcome o;
        for (int k = 0; k < n; ++k) {
          solveTensions("minimum_norm", d.A, ws, lo, hi, nullptr, o);
          sink += o.r.f[0];
        }
        auto t2 = clk::now();
        const double ik = std::chrono::duration<double>(t1 - t0).count() / n;
        const double ten = std::chrono::duration<double>(t2 - t1).count() / n;
        return std::make_tuple(ik, ten, sink);
      },
      "robot"_a, "pose"_a, "w"_a, "n"_a,
      "Seconds per ik and per minimum-norm tension solve in C++.");
}
