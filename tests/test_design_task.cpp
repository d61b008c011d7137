// Task-based design: families, evaluation along a trajectory, optimisers (docs/task-design.md).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <random>

#include "cablekit/cablekit.hpp"
#include "cablekit/design/family.hpp"
#include "cablekit/design/optimize.hpp"
#include "cablekit/design/task.hpp"
#include "support.hpp"

namespace cablekit {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::VectorXd paperDesign() {  // Ennaiem Table 3, I*
  Eigen::VectorXd p(9);
  p << -0.375, -0.39, 0.375, -0.26, 0.375, 0.18, -0.375, 0.39, 0.1;
  return p;
}

std::string errorOf(const std::string& yaml) {
  try {
    loadDesignFamilyFromString(yaml, "fam.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(DesignFamily, EnnaiemFamilyHasTable2BoundsAndMapsTheDesignVector) {
  const DesignFamily f = loadDesignFamily("ennaiem");
  ASSERT_EQ(f.size(), 9);
  const double lo[] = {-0.375, -0.385, 0, -0.385, 0, 0, -0.375, 0, 0.1};
  const double hi[] = {0, 0, 0.375, 0, 0.375, 0.385, 0, 0.385, 0.15};
  for (int i = 0; i < 9; ++i) {
    EXPECT_NEAR(f.lowerBounds()[i], lo[i], 1e-15) << f.parameters[i].name;
    EXPECT_NEAR(f.upperBounds()[i], hi[i], 1e-15) << f.parameters[i].name;
  }
  // A design on the frame: the pulley centres and the square of side c, B1 upper left.
  Eigen::VectorXd p(9);
  p << -0.375, -0.2, 0.1, -0.385, 0.375, 0.3, -0.2, 0.385, 0.12;
  const RobotModel m = f.model(p);
  EXPECT_EQ(m.cable(0).exit.point, Vec3(-0.375, -0.2, 0));
  EXPECT_EQ(m.cable(1).exit.point, Vec3(0.1, -0.385, 0));
  EXPECT_EQ(m.cable(0).attachment.point, Vec3(-0.06, 0.06, 0));
  EXPECT_EQ(m.cable(1).attachment.point, Vec3(0.06, 0.06, 0));
  EXPECT_EQ(m.cable(2).attachment.point, Vec3(0.06, -0.06, 0));
  EXPECT_EQ(m.cable(3).attachment.point, Vec3(-0.06, -0.06, 0));
  EXPECT_NEAR(m.platform().inertia(2, 2), 0.5 * 0.12 * 0.12 / 6, 1e-15);  // uniform plate
  EXPECT_EQ(m.platform().mass, 0.5);                                      // Table 1
  EXPECT_NEAR(m.cable(0).exit.radius, 0.037, 1e-15);
  EXPECT_EQ(m.cable(3).f_min, 0.5);
  EXPECT_EQ(m.cable(3).f_max, 15);
  // Round trip: the parameters read back from the model.
  EXPECT_LT((f.parametersOf(m.spec()) - p).norm(), 1e-15);
  // (17) by projection: a1 = -0.3, b1 = -0.38 is nearest to the bottom edge.
  Eigen::VectorXd q = p;
  q[0] = -0.3, q[1] = -0.38;
  const Eigen::VectorXd r = f.repaired(q);
  EXPECT_NEAR(r[0], -0.3, 1e-15);
  EXPECT_NEAR(r[1], -0.385, 1e-15);
  // The paper's I* has b1 = -0.39, outside the frame: clamped onto its corner.
  const Eigen::VectorXd s = f.repaired(paperDesign());
  EXPECT_NEAR(s[1], -0.385, 1e-15);
  EXPECT_NEAR(s[7], 0.385, 1e-15);
  // Collision edges of (9): m1 = B1B4 (down the left side), m2 = B2B3.
  const UnitVectors e = f.collisionEdges(m.spec());
  EXPECT_LT((e.col(0) - Vec3(0, -0.12, 0)).norm(), 1e-15);
  EXPECT_LT((e.col(1) - Vec3(0, -0.12, 0)).norm(), 1e-15);
  EXPECT_LT((e.col(2) + e.col(1)).norm(), 1e-15);
  EXPECT_LT((e.col(3) + e.col(0)).norm(), 1e-15);
}

TEST(DesignFamily, ErrorsNameFileLineColumnAndKey) {
  const std::string head = "name: f\nrobot: ennaiem\n";
  std::string e = errorOf(head +
                          "parameters:\n  - {name: a, bounds: [0, 1], drives: [{quantity: "
                          "exits, cable: c1, component: x}]}\n");
  EXPECT_NE(e.find("fam.yaml:4:51: key 'parameters[0].drives[0].quantity'"), std::string::npos)
      << e;
  EXPECT_NE(e.find("did you mean 'exit'"), std::string::npos) << e;
  e = errorOf(head +
              "parameters:\n  - {name: a, bounds: [0, 1], drives: [{quantity: exit, "
              "cable: c9, component: x}]}\n");
  EXPECT_NE(e.find("no cable 'c9'"), std::string::npos) << e;
  e = errorOf(head +
              "parameters:\n  - {name: a, bounds: [1, 0], drives: [{quantity: exit, "
              "cable: c1, component: x}]}\n");
  EXPECT_NE(e.find("must be below upper"), std::string::npos) << e;
  e = errorOf(head + "paramters: []\n");
  EXPECT_NE(e.find("fam.yaml:3:1: key 'paramters'"), std::string::npos) << e;
  e = errorOf(head +
              "parameters:\n  - {name: a, bounds: [0, 1], drives: [{quantity: exit, "
              "cable: c1, component: z}]}\n");
  EXPECT_NE(e.find("no z component"), std::string::npos) << e;
}

/// Trajectory holding pose x for one second (two knots, zero rates).
Trajectory holdAt(const Pose& x, int knots = 2) {
  std::vector<double> t;
  Eigen::MatrixXd q(x.size(), knots), z = Eigen::MatrixXd::Zero(x.size(), knots);
  for (int j = 0; j < knots; ++j) t.push_back(j), q.col(j) = x;
  return Trajectory(MotionPattern::PlanarRigid, t, q, z, z);
}

TEST(TaskEvaluation, ClosedFormsOnAFourFoldSymmetricRobot) {
  // Eyelets at the corners (+-H, +-H); attachments at radius rho turned by +-delta (alternating)
  // from the eyelet directions. Mirror symmetry about x and y: A A^T = diag(4 ux^2, 4 uy^2,
  // 4 m^2) with u, m of cable 1 (m = (B x u)_z); A (1,1,1,1) = 0, so at zero wrench the
  // minimum-norm tensions all equal T_min.
  const double H = 0.4, rho = 0.07, delta = 0.5, L = rho;  // platform radius = rho
  std::string y =
      "name: sym\nmotion: planar_rigid\nplatform: {mass: 0.5, inertia: [0, 0, 0.001]}\n"
      "workspace: {min: [-0.1, -0.1, -0.5], max: [0.1, 0.1, 0.5]}\ndefaults: {f_min: 1, f_max: "
      "20}\ncables:\n";
  for (int i = 0; i < 4; ++i) {
    const double phi = kPi / 4 + i * kPi / 2;
    y += fmt::format(
        "  - {{name: c{}, exit: {{type: eyelet, point: [{}, {}]}}, attachment: {{point: [{}, "
        "{}]}}}}\n",
        i + 1, H * std::sqrt(2.0) * std::cos(phi), H * std::sqrt(2.0) * std::sin(phi),
        rho * std::cos(phi + (i % 2 ? -delta : delta)),
        rho * std::sin(phi + (i % 2 ? -delta : delta)));
  }
  const RobotModel r = loadRobotFromString(y, "sym.yaml");
  const std::string fam =
      "name: sym\nrobot: ROBOT\nparameters:\n  - {name: a, bounds: [0, 1], drives: [{quantity: "
      "ea, scale: 1}]}\n";
  // The family needs its robot as a file: write it beside the test's scratch files.
  const std::string dir = ::testing::TempDir();
  {
    std::FILE* fp = std::fopen((dir + "/sym.yaml").c_str(), "w");
    std::fputs(y.c_str(), fp);
    std::fclose(fp);
  }
  std::string famText = fam;
  famText.replace(famText.find("ROBOT"), 5, dir + "/sym.yaml");
  const DesignFamily f = loadDesignFamilyFromString(famText);
  TaskOptions o;
  o.alpha_lim = 0;
  const TaskEvaluator ev(f, taskSamples(holdAt(Pose::Zero(3))), o);
  const TaskEvaluation e = ev.evaluate(r);
  const Vec2 E(H, H), B(rho * std::cos(kPi / 4 + delta), rho * std::sin(kPi / 4 + delta));
  const Vec2 u = (E - B).normalized();
  const double m = B.x() * u.y() - B.y() * u.x();
  const double eig[3] = {4 * u.x() * u.x(), 4 * u.y() * u.y(), 4 * m * m / (L * L)};
  const double dex = std::sqrt(*std::min_element(eig, eig + 3) / *std::max_element(eig, eig + 3));
  EXPECT_NEAR(e.c3, 1 - dex, 1e-12);
  EXPECT_NEAR(e.c2, 1 - dex * dex, 1e-12);   // equal k_i = 1/L_i: K = k A A^T
  EXPECT_NEAR(e.c1_bound, 1.0 / 20, 1e-12);  // all tensions at T_min
  EXPECT_NEAR(e.c1_per_cable_max, 1.0, 1e-12);
  EXPECT_EQ(e.tension_violations, 0);
  EXPECT_NEAR(e.weighted, 0.45 * e.c1 + 0.45 * e.c2 + 0.1 * e.c3, 1e-15);
  EXPECT_TRUE(TaskEvaluator::fastPathApplies(r));
  const TaskEvaluation g = ev.evaluateGeneral(r);
  EXPECT_NEAR(g.c2, e.c2, 1e-12);
  EXPECT_NEAR(g.c3, e.c3, 1e-12);
  // A tension bound below T_min + the wrench: (8) fails at every point; psi (1 + 1).
  TaskOptions o2 = o;
  o2.external = (Wrench(3) << 100, 0, 0).finished();
  const TaskEvaluation h = TaskEvaluator(f, taskSamples(holdAt(Pose::Zero(3))), o2).evaluate(r);
  EXPECT_EQ(h.tension_violations, 2);
  EXPECT_NEAR(h.penalty_tension, 2 * o.penalty, 1e-12);
  EXPECT_NEAR(h.objective, h.weighted + 2 * o.penalty, 1e-12);
}

TEST(TaskEvaluation, QuasiStaticTensionsMatchTheStaticsLayer) {
  // Zero velocity and acceleration on a tilted table: the tensions are the minimum-norm solution
  // of A T = -w_gravity (statics layer) at every sample.
  const DesignFamily f = loadDesignFamily("ennaiem");
  const Trajectory tr = loadTrajectory("ennaiem_figure8");
  TaskOptions o;
  o.dynamics = false;
  const TaskEvaluator ev(f, taskSamples(tr), o);
  RobotSpec s = f.base;
  s.plane_tilt = 0.3;  // 17 deg: in-plane weight 0.5 g sin(0.3)
  const RobotModel m(s);
  TaskProfile prof;
  ev.evaluateGeneral(m, &prof);
  KinematicsData kin(m);
  CableVector lo = CableVector::Constant(4, 0.5), hi = CableVector::Constant(4, 15);
  double worst = 0;
  for (int j = 0; j < tr.size(); j += 10) {
    ASSERT_EQ(inverseKinematics(m, tr.poses().col(j), kin), KinematicsStatus::Ok);
    Wrench wg;
    gravityWrench(m, kin.rotation, m.effectiveGravity(), wg);
    MinimumNormResult r;
    minimumNormTensions(kin.A, -wg, lo, hi, {}, r);
    ASSERT_TRUE(r.ok());
    worst = std::max(worst, (prof.tensions.col(j) - r.f).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(TaskEvaluation, DynamicTensionsBalanceTheNewtonEulerWrench) {
  // Ennaiem (5) by hand at every knot: A T = m a - m g (force), Izz alpha (moment, centred com).
  const DesignFamily f = loadDesignFamily("ennaiem");
  const Trajectory tr = loadTrajectory("ennaiem_figure8");
  const TaskEvaluator ev(f, taskSamples(tr), {});
  const RobotModel m = f.model(f.repaired(paperDesign()));
  TaskProfile prof;
  ev.evaluateGeneral(m, &prof);
  KinematicsData kin(m);
  double worst = 0;
  for (int j = 0; j < tr.size(); ++j) {
    ASSERT_EQ(inverseKinematics(m, tr.poses().col(j), kin), KinematicsStatus::Ok);
    const Eigen::Vector3d acc = tr.accelerations().col(j);
    const Eigen::Vector3d w(0.5 * acc[0], 0.5 * acc[1], m.platform().inertia(2, 2) * acc[2]);
    worst = std::max(worst, (kin.A * prof.tensions.col(j) - w).norm());
  }
  EXPECT_LT(worst, 1e-10);
}

TEST(TaskEvaluation, FastPathEqualsTheGeneralPath) {
  const DesignFamily f = loadDesignFamily("ennaiem");
  const TaskEvaluator ev(f, taskSamples(loadTrajectory("ennaiem_figure8")), {});
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < 30; ++k) {
    Eigen::VectorXd p = f.lowerBounds();
    for (int i = 0; i < 9; ++i) p[i] += u(rng) * (f.upperBounds()[i] - f.lowerBounds()[i]);
    const RobotModel m = f.model(p);
    ASSERT_TRUE(TaskEvaluator::fastPathApplies(m));
    const TaskEvaluation a = ev.evaluate(m), b = ev.evaluateGeneral(m);
    EXPECT_NEAR(a.c1, b.c1, 1e-10);
    EXPECT_NEAR(a.c2, b.c2, 1e-10);
    EXPECT_NEAR(a.c3, b.c3, 1e-10);
    EXPECT_NEAR(a.objective, b.objective, 1e-9);
    EXPECT_EQ(a.tension_violations, b.tension_violations);
    EXPECT_EQ(a.angle_violations, b.angle_violations);
    EXPECT_NEAR(a.min_angle, b.min_angle, 1e-10);
    EXPECT_NEAR(a.max_tension, b.max_tension, 1e-11 * b.max_tension);
  }
}

TEST(TaskEvaluation, AnglesAgreeWithTheIndicesLayer) {
  // Unsigned (9) against cablePlatformAngles along the figure-eight.
  const DesignFamily f = loadDesignFamily("ennaiem");
  const Trajectory tr = loadTrajectory("ennaiem_figure8");
  TaskOptions o;
  o.signed_angle = false;
  const TaskEvaluator ev(f, taskSamples(tr), o);
  const RobotModel m = loadRobot("ennaiem");
  TaskProfile prof;
  ev.evaluateGeneral(m, &prof);
  KinematicsData kin(m);
  const UnitVectors edges = f.collisionEdges(m.spec());
  for (int j = 0; j < tr.size(); j += 7) {
    ASSERT_EQ(inverseKinematics(m, tr.poses().col(j), kin), KinematicsStatus::Ok);
    CableVector alpha;
    EXPECT_NEAR(prof.min_angle[j], cablePlatformAngles(m, kin, edges, alpha), 1e-12);
  }
}

TEST(TaskEvaluation, FrameConstraintAsPenaltyAndAsProjection) {
  // (17) with P1 moved into the frame's interior, 175 mm from the left edge and 185 mm from the
  // bottom one: as a penalty, one violating pulley adds psi (1 + 1/4) (graded) or psi; as a
  // projection, P1 is moved onto the nearest edge and nothing is violated.
  DesignFamily f = loadDesignFamily("ennaiem");
  Eigen::VectorXd p = paperDesign();
  p[1] = -0.385, p[7] = 0.385;  // I* within Table 2
  p[0] = -0.2, p[1] = -0.2;
  const TaskSamples samples = taskSamples(loadTrajectory("ennaiem_figure8"));
  f.frame.mode = FrameConstraint::Mode::Penalty;
  TaskOptions o;
  {
    const TaskEvaluation e = TaskEvaluator(f, samples, o).evaluate(p);
    EXPECT_EQ(e.frame_violations, 1);
    EXPECT_NEAR(e.max_frame_distance, 0.175, 1e-12);
    EXPECT_NEAR(e.penalty_frame, o.penalty * 1.25, 1e-12);
    EXPECT_NEAR(e.objective, e.weighted + e.penalty_tension + e.penalty_angle + e.penalty_frame,
                1e-12);
    EXPECT_FALSE(e.feasible());
  }
  o.graded_penalty = false;
  EXPECT_NEAR(TaskEvaluator(f, samples, o).evaluate(p).penalty_frame, o.penalty, 0);
  // Within the tolerance of the boundary: no penalty.
  Eigen::VectorXd q = p;
  q[0] = -0.375 + 0.4 * f.frame.tolerance;
  EXPECT_EQ(TaskEvaluator(f, samples, o).evaluate(q).frame_violations, 0);
  f.frame.mode = FrameConstraint::Mode::Project;
  const RobotModel m = f.model(p);
  EXPECT_NEAR(m.cable(0).exit.point.x(), -0.375, 1e-15);
  EXPECT_NEAR(m.cable(0).exit.point.y(), -0.2, 1e-15);
  const TaskEvaluation e = TaskEvaluator(f, samples, o).evaluate(p);
  EXPECT_EQ(e.frame_violations, 0);
  EXPECT_EQ(e.penalty_frame, 0.0);
  // The projected design is the design with P1 on the edge, evaluated as such.
  Eigen::VectorXd onEdge = p;
  onEdge[0] = -0.375;
  EXPECT_NEAR(e.objective, TaskEvaluator(f, samples, o).evaluate(onEdge).objective, 1e-12);
}

TEST(TaskEvaluation, PaperDesignOnTheFigureEight) {
  // Table 3: F = 0.35, C1 = 0.124, C2 = 0.588, C3 = 0.3 on the recorded task (not published);
  // here on the built-in figure-eight. Printed for docs/task-design.md.
  const DesignFamily f = loadDesignFamily("ennaiem");
  const TaskEvaluator ev(f, taskSamples(loadTrajectory("ennaiem_figure8")), {});
  const RobotModel m = loadRobot("ennaiem");  // I* as published (b1 = -0.39)
  const TaskEvaluation e = ev.evaluate(m);
  std::printf(
      "I*: F %.4f (weighted %.4f) C1 %.4f (per-cable max %.4f) C2 %.4f C3 %.4f; violations "
      "T %d alpha %d frame %d; T %.3f..%.3f N; min alpha %.2f deg (cable %d)\n",
      e.objective, e.weighted, e.c1, e.c1_per_cable_max, e.c2, e.c3, e.tension_violations,
      e.angle_violations, e.frame_violations, e.min_tension, e.max_tension, e.min_angle * 180 / kPi,
      e.min_angle_cable + 1);
  EXPECT_EQ(e.points, 331);
  EXPECT_EQ(e.tension_violations, 0);
  EXPECT_NEAR(e.c3, 0.3, 0.1);
  EXPECT_NEAR(e.c2, 0.588, 0.15);
  EXPECT_NEAR(e.c1, 0.124, 0.1);
}

}  // namespace
}  // namespace cablekit

namespace cablekit {
namespace {

TaskEvaluator figureEightEvaluator() {
  return TaskEvaluator(loadDesignFamily("ennaiem"), taskSamples(loadTrajectory("ennaiem_figure8")),
                       {});
}

// Least improvement of F asserted after 6 PSO generations of 12 particles (measured 0.3841 ->
// 0.2987, seed 5).
constexpr double kPsoProgress = 0.05;

TEST(TaskOptimizer, PsoImprovesTheObjectiveWithinTheBoundsAndIsReproducible) {
  const TaskEvaluator ev = figureEightEvaluator();
  TaskOptimizeOptions o;
  o.population = 12, o.generations = 6, o.block = 3, o.seed = 5, o.threads = 2;
  const TaskOptimizeResult a = optimizeTask(ev, o);
  ASSERT_EQ(a.history.size(), 3u);  // the initial population and two blocks
  // Real progress: the final best beats the initial population's best, recomputed here by
  // evaluating a run of zero generations (the same seed draws the same initial population).
  {
    TaskOptimizeOptions z = o;
    z.generations = 0;
    const TaskOptimizeResult init = optimizeTask(ev, z);
    ASSERT_EQ(init.population.rows(), o.population);
    double initialBest = 1e300;
    for (Eigen::Index i = 0; i < init.population.rows(); ++i)
      initialBest = std::min(
          initialBest, ev.evaluate(Eigen::VectorXd(init.population.row(i).transpose())).objective);
    EXPECT_NEAR(a.history.front().best, initialBest, 1e-12);
    const double finalF =
        ev.evaluate(Eigen::VectorXd(a.best)).objective;  // recomputed, not the run's record
    std::printf("PSO: initial best F %.4f, after %d generations %.4f\n", initialBest,
                a.generations_done, finalF);
    EXPECT_LT(finalF, initialBest - kPsoProgress);
  }
  EXPECT_EQ(a.generations_done, 6);
  const Eigen::VectorXd lo = ev.family().lowerBounds(), hi = ev.family().upperBounds();
  for (Eigen::Index i = 0; i < a.population.rows(); ++i)
    for (Eigen::Index k = 0; k < 9; ++k) {
      EXPECT_GE(a.population(i, k), lo[k]);
      EXPECT_LE(a.population(i, k), hi[k]);
    }
  EXPECT_NEAR(a.evaluation.objective, a.history.back().best, 1e-12);  // repair keeps F
  // Same seed, one thread: the same designs.
  o.threads = 1;
  const TaskOptimizeResult b = optimizeTask(ev, o);
  EXPECT_EQ((a.population - b.population).cwiseAbs().maxCoeff(), 0.0);
  // Another seed: another run.
  o.seed = 6;
  EXPECT_GT((optimizeTask(ev, o).population - a.population).cwiseAbs().maxCoeff(), 0.0);
}

TEST(TaskOptimizer, StopAndResumeGiveTheUninterruptedRun) {
  const TaskEvaluator ev = figureEightEvaluator();
  TaskOptimizeOptions o;
  o.population = 8, o.generations = 4, o.block = 2, o.seed = 9, o.threads = 2;
  const TaskOptimizeResult full = optimizeTask(ev, o);
  const std::string file = ::testing::TempDir() + "/cablekit_task_population.csv";
  std::atomic<bool> stop{false};
  o.checkpoint = file;
  o.stop = &stop;
  o.progress = [&](const TaskProgress& p) {
    if (p.generation >= 2) stop = true;
  };
  const TaskOptimizeResult first = optimizeTask(ev, o);
  EXPECT_EQ(first.status, TaskOptimizeStatus::Stopped);
  EXPECT_EQ(first.generations_done, 2);
  o.stop = nullptr, o.progress = {};
  o.resume = file;
  const TaskOptimizeResult rest = optimizeTask(ev, o);
  EXPECT_EQ(rest.status, TaskOptimizeStatus::Finished);
  EXPECT_EQ(rest.generations_done, 4);
  EXPECT_EQ((rest.population - full.population).cwiseAbs().maxCoeff(), 0.0);
  // A resume file of another seed is refused with the seed to use.
  o.seed = 10;
  try {
    optimizeTask(ev, o);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--seed 9"), std::string::npos) << e.what();
  }
}

// A spread that plays two processes (TaskOptimizeOptions::spread, design task --mpi): the second
// share first, then the first; each share writes its own rows only, and the run is the one
// without a spread, bit for bit.
TEST(TaskOptimizer, SpreadBatchesGiveTheUnspreadRun) {
  const TaskEvaluator ev = figureEightEvaluator();
  for (const TaskAlgorithm alg : {TaskAlgorithm::PSO, TaskAlgorithm::NSGA2}) {
    TaskOptimizeOptions o;
    o.algorithm = alg;
    o.population = 12, o.generations = 3, o.block = 3, o.seed = 7, o.threads = 1;
    const TaskOptimizeResult plain = optimizeTask(ev, o);
    int batches = 0;
    bool ownRowsOnly = true;
    o.spread = [&](int n, int width, double* out, const std::function<void(int, int)>& evaluate) {
      ++batches;
      const int half = n / 2;
      std::fill(out, out + n * width, std::nan(""));
      evaluate(half, n - half);
      for (int i = 0; i < half * width; ++i) ownRowsOnly = ownRowsOnly && std::isnan(out[i]);
      evaluate(0, half);
    };
    const TaskOptimizeResult spread = optimizeTask(ev, o);
    EXPECT_TRUE(ownRowsOnly) << toString(alg);
    EXPECT_GT(batches, o.generations) << toString(alg);  // the first population and each step
    EXPECT_TRUE(spread.population == plain.population) << toString(alg);
    EXPECT_TRUE(spread.objectives == plain.objectives) << toString(alg);
    EXPECT_TRUE(spread.best == plain.best) << toString(alg);
  }
  TaskOptimizeOptions o;
  o.algorithm = TaskAlgorithm::SADE;
  o.spread = [](int, int, double*, const std::function<void(int, int)>&) {};
  EXPECT_NE(o.validate().find("sade evaluates one design at a time"), std::string::npos)
      << o.validate();
}

TEST(TaskOptimizer, Nsga2FrontIsNonDominatedAndFeasible) {
  const TaskEvaluator ev = figureEightEvaluator();
  TaskOptimizeOptions o;
  o.algorithm = TaskAlgorithm::NSGA2;
  o.population = 16, o.generations = 4, o.block = 2, o.seed = 3;
  const TaskOptimizeResult r = optimizeTask(ev, o);
  ASSERT_EQ(r.objectives.cols(), 3);
  ASSERT_FALSE(r.front.empty()) << "an empty front proves nothing";
  // Recompute every individual's criteria (C1, C2, C3) and feasibility from its design.
  const Eigen::Index n = r.population.rows();
  Eigen::MatrixXd c(n, 3);
  std::vector<bool> feasible(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const TaskEvaluation e = ev.evaluate(Eigen::VectorXd(r.population.row(i).transpose()));
    c.row(i) << e.c1, e.c2, e.c3;
    feasible[static_cast<size_t>(i)] = e.feasible();
  }
  auto dominates = [&](Eigen::Index j, Eigen::Index i) {
    return (c.row(j).array() <= c.row(i).array()).all() &&
           (c.row(j).array() < c.row(i).array()).any();
  };
  std::vector<bool> inFront(static_cast<size_t>(n), false);
  for (int i : r.front) {
    ASSERT_GE(i, 0);
    ASSERT_LT(i, n);
    inFront[static_cast<size_t>(i)] = true;
    EXPECT_TRUE(feasible[static_cast<size_t>(i)]) << "front member " << i << " is infeasible";
    // Feasible designs carry no penalty: the reported objectives are the criteria.
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(r.objectives(i, k), c(i, k), 1e-12) << i << " " << k;
  }
  // The front is exactly the feasible designs no feasible design dominates.
  int feasibleCount = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!feasible[static_cast<size_t>(i)]) continue;
    ++feasibleCount;
    bool dominated = false;
    for (Eigen::Index j = 0; j < n; ++j)
      dominated = dominated || (feasible[static_cast<size_t>(j)] && dominates(j, i));
    EXPECT_EQ(inFront[static_cast<size_t>(i)], !dominated)
        << "design " << i
        << (dominated ? " is dominated but on the front"
                      : " is non-dominated but missing from the front");
  }
  std::printf("NSGA-II: %d of %d designs feasible, front of %zu\n", feasibleCount,
              static_cast<int>(n), r.front.size());
}

}  // namespace
}  // namespace cablekit
