// Whole-workspace jobs: Table 2.1 of the thesis (three 500 x 500 grids, six indices, on every
// core) and the maps of Figs 2.6-2.11 (three orientations per robot).
#include <benchmark/benchmark.h>

#include <numbers>

#include "cablekit/cablekit.hpp"

using namespace cablekit;

namespace {

// Table 2.1: Feriba-3, CDDR and CDHD at theta_e = 0, 500 x 500, statistics in the reference circle.
void BM_Table21_ThreeRobots_500x500(benchmark::State& state) {
  std::vector<RobotModel> robots;
  std::vector<PlanarComparisonSetup> setups;
  for (const char* n : {"feriba3", "cddr", "cdhd"}) {
    robots.push_back(loadRobot(n));
    setups.push_back(planarComparisonSetup(robots.back()));
  }
  for (auto _ : state) {
    double sum = 0;
    for (size_t k = 0; k < robots.size(); ++k) {
      const GridResult r = planarComparisonGrid(robots[k], setups[k], 500, 0.0, true);
      for (int c = 0; c < 6; ++c) sum += statistics(r, c).mean;
    }
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_Table21_ThreeRobots_500x500)->Unit(benchmark::kMillisecond)->UseRealTime();

// One robot's maps of Figs 2.6-2.11: the whole square at -30, 0 and 30 deg, 201 x 201.
void BM_ComparisonMaps_cdhd_3x201x201(benchmark::State& state) {
  const RobotModel r = loadRobot("cdhd");
  const PlanarComparisonSetup s = planarComparisonSetup(r);
  for (auto _ : state)
    for (const double deg : {-30.0, 0.0, 30.0}) {
      const GridResult g = planarComparisonGrid(r, s, 201, deg * std::numbers::pi / 180, false);
      benchmark::DoNotOptimize(g.values.data());
    }
}
BENCHMARK(BM_ComparisonMaps_cdhd_3x201x201)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
