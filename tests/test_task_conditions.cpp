// Named pose indices and task conditions (workspace/pose_indices.hpp, design/conditions.hpp;
// docs/task-design.md, "Task conditions").
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "cablekit/cablekit.hpp"
#include "cli_run.hpp"
#include "support.hpp"

namespace cablekit {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::VectorXd paperDesign() {  // Ennaiem Table 3, I*, inside the frame of (17)
  Eigen::VectorXd p(9);
  p << -0.375, -0.385, 0.375, -0.26, 0.375, 0.18, -0.375, 0.385, 0.1;
  return p;
}

TaskEvaluator evaluatorWith(std::vector<TaskCondition> conditions, bool graded = true) {
  TaskOptions o;
  o.conditions = std::move(conditions);
  o.graded_penalty = graded;
  return TaskEvaluator(loadDesignFamily("ennaiem"), taskSamples(loadTrajectory("ennaiem_figure8")),
                       o);
}

TaskCondition parse(const std::string& s) {
  return parseTaskCondition(s, MotionPattern::PlanarRigid);
}

double relTol(double v) {
  return 1e-12 * std::max(1.0, std::abs(v));
}

TEST(PoseIndices, NamesAndLookupWithTheClosestName) {
  const RobotModel m = loadRobot("sophia4");
  const auto all = poseIndices(poseIndexSettings(m));
  ASSERT_EQ(all.size(), poseIndexNames().size());
  for (size_t k = 0; k < all.size(); ++k) EXPECT_EQ(all[k].name, poseIndexNames()[k]);
  EXPECT_EQ(poseIndex("stiffness", poseIndexSettings(m)).name, "stiffness");
  try {
    (void)poseIndex("dexterty", poseIndexSettings(m));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'dexterity'"), std::string::npos)
        << e.what();
  }
}

TEST(PoseIndices, AgreeWithDirectCallsOfTheIndicesAndStatics) {
  std::mt19937_64 rng(11);
  for (const char* name : {"sophia4", "ennaiem", "cube"}) {
    const RobotModel m = loadRobot(name);
    const PoseIndexSettings s = poseIndexSettings(m);
    const PoseIndex iF = poseIndex("iF", s), dex = poseIndex("dexterity", s),
                    clo = poseIndex("closure", s), ang = poseIndex("angle", s);
    KinematicsData k(m);
    WrenchSetWorkspace ws;
    int checked = 0;
    for (int t = 0; t < 40; ++t) {
      const Pose x = test::randomPose(m, rng, 0.8);
      if (inverseKinematics(m, x, trackingBlocks(m, x), k) != KinematicsStatus::Ok) continue;
      double v = 0;
      iF.f(m, x, k, &v);
      ManipulabilityIndices mi;
      const bool ok =
          availableWrenchSet(k.A, s.f_min, s.f_max, ws) == WrenchSetStatus::Ok &&
          manipulabilityIndices(ws, forceDimensions(m.motion()), mi) == WrenchSetStatus::Ok;
      if (ok) {
        EXPECT_EQ(v, mi.force) << name;
        ++checked;
      } else {
        EXPECT_TRUE(std::isnan(v)) << name;
      }
      double d = 0, direct = 0;
      dex.f(m, x, k, &d);
      ASSERT_EQ(dexterity(m, k, DexterityOptions{}, direct), IndexStatus::Ok);
      EXPECT_EQ(d, direct) << name;
      clo.f(m, x, k, &d);
      EXPECT_EQ(d == 1.0, wrenchClosure(k.A).closed()) << name;
      // The angle index wraps smallestCablePlatformAngle (checked against Ennaiem (9) below);
      // here only that it is undefined off the plane.
      ang.f(m, x, k, &d);
      if (!isPlanar(m.motion())) {
        EXPECT_TRUE(std::isnan(d)) << name;
      }
    }
    EXPECT_GT(checked, 5) << name;
  }
}

TEST(PoseIndices, HullAngleIsTheSmallerOfTheTwoSideAnglesOfEnnaiem9) {
  // On Ennaiem's square platform the hull sides at B_i run to its two neighbours: the smallest of
  // cablePlatformAngles with m_i = B_next - B_i and with m_i = B_prev - B_i.
  const RobotModel m = loadRobot("ennaiem");
  KinematicsData k(m);
  PlatformEdges next(3, 4), prev(3, 4);
  for (int i = 0; i < 4; ++i) {
    const Vec3 b = m.cable(i).attachment.point;
    next.col(i) = m.cable((i + 1) % 4).attachment.point - b;
    prev.col(i) = m.cable((i + 3) % 4).attachment.point - b;
  }
  std::mt19937_64 rng(3);
  for (int t = 0; t < 50; ++t) {
    const Pose x = test::randomPose(m, rng, 0.7);
    ASSERT_EQ(inverseKinematics(m, x, k), KinematicsStatus::Ok);
    CableVector a;
    const double expected =
        std::min(cablePlatformAngles(m, k, next, a), cablePlatformAngles(m, k, prev, a));
    EXPECT_NEAR(smallestCablePlatformAngle(m, k), expected, 1e-12);
  }
}

TEST(TaskConditions, TrajectoryValuesAreTheReducedIndicesAtThePoses) {
  const RobotModel m = loadDesignFamily("ennaiem").model(paperDesign());
  const std::vector<Pose> poses = taskSamples(loadTrajectory("ennaiem_figure8")).poses;
  // Independently: the index functions of the indices and statics layers at every pose.
  const PoseIndexSettings s = poseIndexSettings(m);
  KinematicsData k(m);
  WrenchSetWorkspace ws;
  std::vector<double> iF;
  double sumDex = 0, maxI = -INFINITY;
  for (const Pose& x : poses) {
    ASSERT_EQ(inverseKinematics(m, x, k), KinematicsStatus::Ok);
    ManipulabilityIndices mi;
    ASSERT_EQ(availableWrenchSet(k.A, s.f_min, s.f_max, ws), WrenchSetStatus::Ok);
    ASSERT_EQ(manipulabilityIndices(ws, 2, mi), WrenchSetStatus::Ok);
    iF.push_back(mi.force);
    double d = 0, in = 0;
    ASSERT_EQ(dexterity(m, k, DexterityOptions{}, d), IndexStatus::Ok);
    ASSERT_EQ(inertialIsotropy(m, k, InertiaOptions{}, in), IndexStatus::Ok);
    sumDex += d;
    maxI = std::max(maxI, in);
  }
  const double minF = *std::min_element(iF.begin(), iF.end()),
               maxF = *std::max_element(iF.begin(), iF.end());
  const double threshold = 0.5 * (minF + maxF);
  const auto above = std::count_if(iF.begin(), iF.end(), [&](double v) { return v >= threshold; });
  const std::vector<TaskCondition> cs = {
      parse("iF >= 1 along trajectory"), parse("minimise 0 dexterity mean along trajectory"),
      parse("maximise 0 inertial max along trajectory"),
      parse(fmt::format("iF measure above {} >= 0 along trajectory", threshold))};
  EXPECT_EQ(cs[0].reduction, TaskCondition::Reduction::Min);  // the default
  const TaskEvaluator ev = evaluatorWith(cs);
  const double n = static_cast<double>(poses.size());
  const double expected[] = {minF, sumDex / n, maxI, static_cast<double>(above) / n};
  ASSERT_TRUE(TaskEvaluator::fastPathApplies(m));
  for (const TaskEvaluation& e : {ev.evaluate(m), ev.evaluateGeneral(m)}) {
    ASSERT_EQ(e.conditions.size(), cs.size());
    for (size_t c = 0; c < cs.size(); ++c)
      EXPECT_NEAR(e.conditions[c].value, expected[c], relTol(expected[c]))
          << cs[c].text(m.motion());
  }
  EXPECT_GT(above, 0);
  EXPECT_LT(above, static_cast<long>(poses.size()));  // the measure is not trivially 0 or 1
}

TEST(TaskConditions, RegionMeasureIsRegionMeasureOfEvaluateGrid) {
  const TaskCondition c =
      parse("closure measure >= 0.01 over rect:-0.3,0.3,-0.3,0.3 points:25 sweep:theta,-20,20,5");
  const TaskCondition cf = parse("iF measure above 5 >= 0.01 over circle:0,0,0.2 points:21");
  const TaskEvaluator ev = evaluatorWith({c, cf});
  const RobotModel m = ev.family().model(paperDesign());
  const TaskEvaluation e = ev.evaluate(m);
  for (const auto& [cond, r] : {std::pair{c, e.conditions[0]}, std::pair{cf, e.conditions[1]}}) {
    const PoseIndex pi = poseIndex(cond.index, poseIndexSettings(m));
    const GridResult g = evaluateGrid(m, cond.region, {pi.name}, pi.f);
    const double expected = regionMeasure(g, 0, cond.threshold);
    EXPECT_NEAR(r.value, expected, relTol(expected)) << cond.text(m.motion());
    EXPECT_GT(expected, 0.0);
  }
  // The sweep is in the grid: 5 orientations from -20 to 20 deg, the worst of them.
  EXPECT_EQ(c.region.sweep.points[0], 5);
  EXPECT_NEAR(c.region.sweep.hi[0], 20 * kDeg, 1e-15);
  EXPECT_EQ(c.region.sweep.reduction, SweepReduction::Worst);
  // The sweep is used: the worst of the orientations loses area against theta = 0 alone.
  TaskCondition flat = c;
  flat.region.sweep = Sweep{};
  EXPECT_LT(e.conditions[0].value, conditionValue(m, flat, {}));
}

TEST(TaskConditions, PenaltiesAndTermsEnterFAsDocumented) {
  const RobotModel m = loadDesignFamily("ennaiem").model(paperDesign());
  const double psi = TaskOptions{}.penalty;
  const TaskEvaluation base = evaluatorWith({}).evaluate(m);
  const double v =
      evaluatorWith({parse("minimise 0 iF along trajectory")}).evaluate(m).conditions[0].value;
  ASSERT_TRUE(std::isfinite(v) && v > 0);
  // Satisfied: nothing added.
  {
    const TaskEvaluation e =
        evaluatorWith({parse(fmt::format("iF >= {} along trajectory", 0.5 * v))}).evaluate(m);
    EXPECT_EQ(e.objective, base.objective);
    EXPECT_TRUE(e.conditions[0].satisfied);
    EXPECT_FALSE(e.conditions[0].binding);
    EXPECT_EQ(e.feasible(), base.feasible());
  }
  // Violated by 20 %: psi (1 + 0.2 / 1.2) graded, psi flat.
  const double limit = 1.2 * v;
  for (const bool graded : {true, false}) {
    const TaskEvaluation b0 = evaluatorWith({}, graded).evaluate(m);
    const TaskEvaluation e =
        evaluatorWith({parse(fmt::format("iF >= {} along trajectory", limit))}, graded).evaluate(m);
    const double expected = graded ? psi * (1 + (limit - v) / limit) : psi;
    EXPECT_NEAR(e.objective - b0.objective, expected, 1e-12 * psi);
    EXPECT_EQ(e.penalty_conditions, e.conditions[0].penalty);
    EXPECT_FALSE(e.conditions[0].satisfied);
    EXPECT_TRUE(e.conditions[0].binding);
    EXPECT_EQ(e.condition_violations, 1);
    EXPECT_FALSE(e.feasible());
  }
  // at_most, violated beyond the scale: the graded penalty saturates at 2 psi.
  {
    const TaskEvaluation e =
        evaluatorWith({parse(fmt::format("iF <= {} along trajectory", 0.25 * v))}).evaluate(m);
    EXPECT_NEAR(e.objective - base.objective, 2 * psi, 1e-12 * psi);
  }
  // Objective terms: + w v (minimise), - w v (maximise), in F and in weightedObjective.
  for (const char* goal : {"minimise", "maximise"}) {
    const double w = 0.3;
    const TaskEvaluation e =
        evaluatorWith({parse(fmt::format("{} {} iF along trajectory", goal, w))}).evaluate(m);
    const double term = (goal[1] == 'i' ? 1.0 : -1.0) * w * v;
    EXPECT_NEAR(e.objective - base.objective, term, 1e-12);
    EXPECT_EQ(e.condition_terms, e.conditions[0].term);
    EXPECT_NEAR(weightedObjective(e, TaskOptions{}.weights), e.objective, 1e-12);
    EXPECT_EQ(e.weighted, base.weighted);
  }
  // Undefined values: 2 psi with a bound (psi flat), psi with a goal only, no term.
  const TaskCondition bounded = parse("iF >= 1 along trajectory");
  EXPECT_EQ(conditionResult(bounded, NAN, psi, true).penalty, 2 * psi);
  EXPECT_EQ(conditionResult(bounded, NAN, psi, false).penalty, psi);
  const ConditionResult g =
      conditionResult(parse("maximise 1 iF along trajectory"), NAN, psi, true);
  EXPECT_EQ(g.penalty, psi);
  EXPECT_EQ(g.term, 0.0);
}

TEST(TaskConditions, PsoWithABindingConditionReturnsADesignThatSatisfiesIt) {
  TaskOptimizeOptions o;
  o.population = 16, o.generations = 15, o.block = 5, o.seed = 1, o.threads = 2;
  const TaskCondition free = parse("minimise 0 iF min along trajectory");
  const TaskOptimizeResult a = optimizeTask(evaluatorWith({free}), o);
  const double unconstrained = a.evaluation.conditions[0].value;
  // A bound the unconstrained optimum violates but Ennaiem's I* meets.
  const TaskEvaluator check = evaluatorWith({free});
  const double paper = check.evaluate(paperDesign()).conditions[0].value;
  ASSERT_LT(unconstrained, paper);
  const double limit = 0.5 * (unconstrained + paper);
  const TaskEvaluator ev = evaluatorWith({parse(fmt::format("iF >= {} along trajectory", limit))});
  ASSERT_FALSE(ev.evaluate(a.best).conditions[0].satisfied);
  const TaskOptimizeResult b = optimizeTask(ev, o);
  EXPECT_TRUE(b.evaluation.conditions[0].satisfied) << b.evaluation.conditions[0].value;
  EXPECT_GE(b.evaluation.conditions[0].value, limit);
  EXPECT_TRUE(b.evaluation.feasible());
  // NSGA-II sees the penalty in each of its three objectives.
  TaskOptimizeOptions n = o;
  n.algorithm = TaskAlgorithm::NSGA2;
  n.generations = 2;
  const TaskOptimizeResult f = optimizeTask(ev, n);
  int penalised = 0;
  for (Eigen::Index i = 0; i < f.population.rows(); ++i) {
    const TaskEvaluation e = ev.evaluate(Eigen::VectorXd(f.population.row(i).transpose()));
    const double pen = e.penalty_tension + e.penalty_angle + e.penalty_frame + e.penalty_conditions;
    EXPECT_NEAR(f.objectives(i, 0), e.c1 + pen, 1e-12);
    EXPECT_NEAR(f.objectives(i, 1), e.c2 + pen, 1e-12);
    EXPECT_NEAR(f.objectives(i, 2), e.c3 + pen, 1e-12);
    if (e.penalty_conditions > 0) ++penalised;
  }
  EXPECT_GT(penalised, 0);  // some individual violates the condition, so its penalty is seen
}

TEST(TaskConditions, GrammarRoundTripsAndNamesTheBadToken) {
  for (const char* s :
       {"iF min >= 5 along trajectory", "maximise 0.1 dexterity mean along trajectory",
        "closure measure >= 0.1 over rect:-0.2,0.2,-0.2,0.2 points:21",
        "minimise 2 tension max <= 12 over circle:0,0,0.1 points:11 "
        "sweep:theta,-30,30,7,mean",
        "iF measure above 5 >= 0.02 over box:-0.1,0.1,-0.1,0.1,-10,10 points:5"}) {
    const TaskCondition c = parse(s);
    EXPECT_EQ(c.text(MotionPattern::PlanarRigid), s);
    EXPECT_EQ(parse(c.text(MotionPattern::PlanarRigid)).text(MotionPattern::PlanarRigid), s);
  }
  auto error = [](const std::string& s) {
    try {
      (void)parse(s);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("iG >= 5 along trajectory")
                .find("token 1 'iG': unknown index 'iG' (did you "
                      "mean 'iF'?)"),
            std::string::npos);
  EXPECT_NE(error("iF >= five along trajectory").find("token 3 'five'"), std::string::npos);
  EXPECT_NE(error("iF >= 5 alng trajectory").find("token 4 'alng'"), std::string::npos);
  EXPECT_NE(error("iF >= 5 over rect:1,2,3").find("token 5 'rect:1,2,3': rect takes 4"),
            std::string::npos);
  EXPECT_NE(error("iF >= 5 over circle:0,0,0.1 sweep:phi,0,1,2").find("'phi' is not a pose"),
            std::string::npos);
  EXPECT_NE(error("iF along trajectory").find("needs a bound"), std::string::npos);
  EXPECT_NE(error("iF >= 5 along trajectory now").find("token 6 'now'"), std::string::npos);
  EXPECT_NE(error("iF >= 5").find("ends early"), std::string::npos);
}

/// The ennaiem family file with `lines` added to its task section; the line of the first one.
std::pair<std::string, int> familyWith(const std::string& lines) {
  std::ifstream in(familyDataDirectory() + "/ennaiem.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string y = ss.str();
  const std::string key = "  generations: 200\n";
  const size_t at = y.find(key);
  EXPECT_NE(at, std::string::npos);
  const std::string head = y.substr(0, at + key.size());
  const int line = static_cast<int>(std::count(head.begin(), head.end(), '\n')) + 2;
  return {head + "  conditions:\n" + lines + y.substr(at + key.size()), line};
}

std::string loadError(const std::string& yaml) {
  try {
    (void)loadDesignFamilyFromString(yaml, "fam.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(TaskConditions, FamilyYamlDeclaresConditionsAsMappingsOrText) {
  const auto [yaml, line] = familyWith(
      "    - {index: iF, along: trajectory, reduce: min, at_least: 5}\n"
      "    - {index: closure, reduce: measure, at_least: 0.1, over: {rect: [-0.2, 0.2, -0.2, "
      "0.2], points: 15, sweep: {coordinate: theta, range_deg: [-30, 30], samples: 3}}}\n"
      "    - maximise 0.1 dexterity mean along trajectory\n");
  const DesignFamily f = loadDesignFamilyFromString(yaml, "fam.yaml");
  ASSERT_EQ(f.task.conditions.size(), 3u);
  const auto mp = MotionPattern::PlanarRigid;
  EXPECT_EQ(f.task.conditions[0].text(mp), "iF min >= 5 along trajectory");
  EXPECT_EQ(f.task.conditions[1].text(mp),
            "closure measure >= 0.1 over rect:-0.2,0.2,-0.2,0.2 points:15 "
            "sweep:theta,-30,30,3,worst");
  EXPECT_EQ(f.task.conditions[2].goal, TaskCondition::Goal::Maximise);
  // Errors name file:line:col and the key.
  const auto at = [&](int l, int col) { return fmt::format("fam.yaml:{}:{}: ", line + l, col); };
  std::string e =
      loadError(familyWith("    - {index: iG, along: trajectory, at_least: 5}\n").first);
  EXPECT_NE(e.find(at(0, 15) + "key 'task.conditions[0].index': unknown index 'iG' (did you mean "
                               "'iF'?)"),
            std::string::npos)
      << e;
  e = loadError(familyWith("    - {index: iF, alng: trajectory, at_least: 5}\n").first);
  EXPECT_NE(
      e.find(at(0, 19) + "key 'task.conditions[0].alng': unknown key (did you mean 'along'?)"),
      std::string::npos)
      << e;
  e = loadError(familyWith("    - {index: iF, along: trajectory}\n").first);
  EXPECT_NE(e.find(at(0, 7) + "key 'task.conditions[0]': a condition needs a bound"),
            std::string::npos)
      << e;
  e = loadError(familyWith("    - iF >= 5 along trajectry\n").first);
  EXPECT_NE(e.find(at(0, 7) + "key 'task.conditions[0]': condition 'iF >= 5 along trajectry': "
                              "token 5 'trajectry'"),
            std::string::npos)
      << e;
  e = loadError(familyWith("    - {index: iF, at_least: 5, over: {rect: [0, 1, 0, 1], sweep: "
                           "{coordinate: tehta, range_deg: [0, 1]}}}\n")
                    .first);
  EXPECT_NE(e.find("key 'task.conditions[0].over.sweep.coordinate': 'tehta' is not a pose "
                   "coordinate (did you mean 'theta'?)"),
            std::string::npos)
      << e;
}

TEST(TaskConditions, CliReportsConditionsAndNamesTheBadToken) {
  const nlohmann::json j = test::runJson(
      "design task --evaluate ennaiem --json --condition 'iF min >= 5 along trajectory' "
      "--condition 'maximise 0.1 dexterity mean along trajectory'");
  const TaskEvaluator ev = evaluatorWith({parse("iF min >= 5 along trajectory"),
                                          parse("maximise 0.1 dexterity mean along trajectory")});
  const TaskEvaluation e = ev.evaluate(loadRobot("ennaiem"));
  const auto& c = j["evaluation"]["conditions"];
  ASSERT_EQ(c.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_NEAR(c[k]["value"].get<double>(), e.conditions[k].value, relTol(e.conditions[k].value));
    EXPECT_EQ(c[k]["satisfied"].get<bool>(), e.conditions[k].satisfied);
  }
  EXPECT_NEAR(j["evaluation"]["F"].get<double>(), e.objective, 1e-12);
  EXPECT_EQ(j["conditions"][0].get<std::string>(), "iF min >= 5 along trajectory");
  test::CliRun r =
      test::run("design task --evaluate ennaiem --condition 'iF >= 5 alng trajectory'");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("--condition: condition 'iF >= 5 alng trajectory': token 4 'alng'"),
            std::string::npos)
      << r.out;
}

}  // namespace
}  // namespace cablekit
