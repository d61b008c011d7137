// Kinematics benchmarks (issue targets: IK + structure matrix <= 60 ns for 8 cables / 6 DOF and
// <= 30 ns for a planar 4-cable robot; FK warm <= 5 us and cold <= 50 us for 8 cables).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "bench_support.hpp"
#include "cablekit/cablekit.hpp"

using namespace cablekit;

namespace {

const RobotModel& spatial8() {
  static const RobotModel r =
      loadRobotFile(std::string(CABLEKIT_TEST_DATA_DIR) + "/robots/spatial8.yaml");
  return r;
}

const RobotModel& planar4() {  // Ennaiem: four pulleys
  static const RobotModel r = loadRobot("ennaiem");
  return r;
}

const RobotModel& planar4Eyelets() {  // CDDR: four eyelets
  static const RobotModel r = loadRobot("cddr");
  return r;
}

using bench::poses;

void ikBench(benchmark::State& state, const RobotModel& r, unsigned parts) {
  const auto xs = poses(r, 256);
  KinematicsData d(r);
  const BlockVector s = r.homeBlocks();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(inverseKinematics(r, xs[i++ & 255], s, d, parts));
    benchmark::DoNotOptimize(d.A.data());
  }
}

void BM_IK_Structure_8cables_6dof(benchmark::State& s) {
  ikBench(s, spatial8(), kStructure);
}

// Baseline in the same run: a straightforward Eigen implementation of the same outputs (CUBE^2
// eqs (4)-(5) and A = [u; Rb x u]), rotation by AngleAxis products, one loop over cables.
void BM_IK_Structure_8cables_6dof_NaiveBaseline(benchmark::State& state) {
  const RobotModel& r = spatial8();
  const auto xs = poses(r, 256);
  const int n = r.numCables();
  Eigen::MatrixXd A(6, n), U(3, n);
  Eigen::VectorXd L(n);
  size_t k = 0;
  for (auto _ : state) {
    const Pose& x = xs[k++ & 255];
    const Mat3 R = (Eigen::AngleAxisd(x[5], Vec3::UnitZ()) *
                    Eigen::AngleAxisd(x[4], Vec3::UnitY()) * Eigen::AngleAxisd(x[3], Vec3::UnitX()))
                       .toRotationMatrix();
    const Vec3 p = x.head<3>();
    for (int i = 0; i < n; ++i) {
      const Vec3 rb = R * r.cable(i).attachment.point;
      const Vec3 v = r.cable(i).exit.point - p - rb;
      L[i] = v.norm();
      const Vec3 u = v / L[i];
      U.col(i) = u;
      A.col(i) << u, rb.cross(u);
    }
    benchmark::DoNotOptimize(A.data());
    benchmark::DoNotOptimize(L.data());
  }
}
void BM_IK_Jacobian_8cables_6dof(benchmark::State& s) {
  ikBench(s, spatial8(), kAll);
}
void BM_IK_Structure_planar_4cables_eyelets(benchmark::State& s) {
  ikBench(s, planar4Eyelets(), kStructure);
}
void BM_IK_Structure_planar_4cables_pulleys(benchmark::State& s) {
  ikBench(s, planar4(), kStructure);
}
void BM_IK_LengthsOnly_planar_4cables_pulleys(benchmark::State& s) {
  ikBench(s, planar4(), kLengthsOnly);
}

void fkBench(benchmark::State& state, const RobotModel& r, bool cold) {
  const auto xs = poses(r, 256);
  KinematicsData d(r);
  std::vector<CableVector> ls;
  std::vector<Pose> starts;
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n01(0, 1);
  for (const Pose& x : xs) {
    inverseKinematics(r, x, d);
    ls.push_back(d.length);
    Pose st = x;  // a warm start as a control loop has it: the previous pose, 1 mm / 0.1 deg away
    for (int k = 0; k < r.dof(); ++k)
      st[k] += (k < translationDof(r.motion()) ? 1e-3 : 1.7e-3) * n01(rng);
    starts.push_back(st);
  }
  ForwardWorkspace ws(r);
  ForwardOptions o;
  o.cold_start = cold;
  ForwardResult res;
  res.pose = r.home();
  size_t i = 0;
  long iters = 0, runs = 0, ok = 0;
  for (auto _ : state) {
    const size_t k = i++ & 255;
    forwardKinematics(r, ls[k], cold ? r.home() : starts[k], o, ws, res);
    benchmark::DoNotOptimize(res.pose.data());
    iters += res.iterations;
    ok += res.status == ForwardStatus::Converged;
    ++runs;
  }
  state.counters["iterations"] = double(iters) / double(runs);
  state.counters["converged"] = double(ok) / double(runs);
}

void BM_FK_Warm_8cables_6dof(benchmark::State& s) {
  fkBench(s, spatial8(), false);
}
void BM_FK_Cold_8cables_6dof(benchmark::State& s) {
  fkBench(s, spatial8(), true);
}
void BM_FK_Warm_planar_4cables(benchmark::State& s) {
  fkBench(s, planar4(), false);
}

void BM_FK_Involute_sophia3(benchmark::State& state) {
  static const RobotModel r = loadRobot("sophia3");
  const auto [a, b] = involuteCablePair(r);
  const auto xs = poses(r, 256);
  KinematicsData d(r);
  std::vector<CableVector> ls;
  for (const Pose& x : xs) {
    inverseKinematics(r, x, d);
    ls.push_back(d.length);
  }
  ForwardResult res;
  size_t i = 0;
  for (auto _ : state) {
    involuteForwardKinematics(r, ls[i++ & 255], a, b, InvoluteOptions{}, res);
    benchmark::DoNotOptimize(res.pose.data());
  }
}

std::vector<StructureMatrix> structureMatrices(const RobotModel& r) {
  KinematicsData d(r);
  std::vector<StructureMatrix> As;
  for (const Pose& x : poses(r, 256)) {
    inverseKinematics(r, x, d);
    As.push_back(d.A);
  }
  return As;
}

void BM_WrenchClosure_planar_4cables(benchmark::State& state) {
  const auto As = structureMatrices(planar4());
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(wrenchClosure(As[i++ & 255]).status);
}

void BM_NullSpaceWrenchClosure_planar_4cables(benchmark::State& state) {
  const auto As = structureMatrices(planar4());
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(nullSpaceWrenchClosure(As[i++ & 255]).status);
}

void BM_CrpmWrenchClosure_planar_4cables(benchmark::State& state) {
  const auto As = structureMatrices(planar4());
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(crpmWrenchClosure(As[i++ & 255]).status);
}

}  // namespace

BENCHMARK(BM_IK_Structure_8cables_6dof);
BENCHMARK(BM_IK_Structure_8cables_6dof_NaiveBaseline);
BENCHMARK(BM_IK_Jacobian_8cables_6dof);
BENCHMARK(BM_IK_Structure_planar_4cables_eyelets);
BENCHMARK(BM_IK_Structure_planar_4cables_pulleys);
BENCHMARK(BM_IK_LengthsOnly_planar_4cables_pulleys);
BENCHMARK(BM_FK_Warm_8cables_6dof);
BENCHMARK(BM_FK_Cold_8cables_6dof);
BENCHMARK(BM_FK_Warm_planar_4cables);
BENCHMARK(BM_FK_Involute_sophia3);
BENCHMARK(BM_WrenchClosure_planar_4cables);
BENCHMARK(BM_NullSpaceWrenchClosure_planar_4cables);
BENCHMARK(BM_CrpmWrenchClosure_planar_4cables);
