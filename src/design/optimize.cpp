// Task-based design optimisers on pagmo2 (include/cablekit/design/optimize.hpp).
#include "cablekit/design/optimize.hpp"

#include <fmt/format.h>

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/algorithms/sade.hpp>
#include <pagmo/algorithms/sga.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/threading.hpp>
#include <pagmo/types.hpp>
#include <pagmo/utils/multi_objective.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "cablekit/error.hpp"

namespace cablekit {

namespace {

/// The pagmo user-defined problem: F of (19) (one objective) or (14) (three objectives).
struct TaskProblem {
  const TaskEvaluator* ev = nullptr;
  std::array<double, 3> weights{0.45, 0.45, 0.1};
  bool multi = false;

  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    const Eigen::VectorXd p = Eigen::Map<const Eigen::VectorXd>(x.data(), std::ssize(x));
    const TaskEvaluation e = ev->evaluate(p);
    // The conditions' penalties enter every objective of (14); their terms only F (19).
    const double pen = e.penalty_tension + e.penalty_angle + e.penalty_frame + e.penalty_conditions;
    if (multi) return {e.c1 + pen, e.c2 + pen, e.c3 + pen};  // (14)
    return {weightedObjective(e, weights)};                  // (19)
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    const Eigen::VectorXd lo = ev->family().lowerBounds(), hi = ev->family().upperBounds();
    return {pagmo::vector_double(lo.data(), lo.data() + lo.size()),
            pagmo::vector_double(hi.data(), hi.data() + hi.size())};
  }
  pagmo::vector_double::size_type get_nobj() const { return multi ? 3u : 1u; }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::constant; }
  std::string get_name() const { return "cablekit task design (Ennaiem (14)/(19))"; }
};

/// Batch evaluation on a fixed number of threads: design k on thread k mod T, so the result does
/// not depend on T (each fitness is a pure function of its design). With a spread, this process
/// evaluates only its share of the batch and the spread fills in the rest.
struct ThreadsBfe {
  unsigned threads = 1;
  TaskBatchSpread spread;
  pagmo::vector_double operator()(const pagmo::problem& p, const pagmo::vector_double& dvs) const {
    const auto nx = p.get_nx(), nf = p.get_nf();
    const size_t n = dvs.size() / nx;
    pagmo::vector_double out(n * nf);
    const TaskProblem* udp = p.extract<TaskProblem>();
    auto range = [&](size_t first, size_t count) {
      auto work = [&](size_t t, size_t T) {
        for (size_t k = first + t; k < first + count; k += T) {
          const pagmo::vector_double x(dvs.begin() + static_cast<std::ptrdiff_t>(k * nx),
                                       dvs.begin() + static_cast<std::ptrdiff_t>((k + 1) * nx));
          const pagmo::vector_double f = udp ? udp->fitness(x) : p.fitness(x);
          std::copy(f.begin(), f.end(), out.begin() + static_cast<std::ptrdiff_t>(k * nf));
        }
      };
      const size_t T = std::max<size_t>(1, std::min<size_t>(threads, count));
      if (T == 1 || !udp) {
        work(0, 1);
        return;
      }
      std::vector<std::thread> pool;
      for (size_t t = 1; t < T; ++t) pool.emplace_back(work, t, T);
      work(0, T);
      for (auto& th : pool) th.join();
    };
    if (!spread) {
      range(0, n);
      return out;
    }
    spread(static_cast<int>(n), static_cast<int>(nf), out.data(), [&](int first, int count) {
      range(static_cast<size_t>(first), static_cast<size_t>(count));
    });
    return out;
  }
  std::string get_name() const { return "cablekit fixed-thread batch evaluator"; }
};

unsigned blockSeed(unsigned seed, int block) {
  // Deterministic per block, so a resumed run draws what an uninterrupted one would.
  std::uint64_t z = (static_cast<std::uint64_t>(seed) << 32) ^ static_cast<std::uint64_t>(block);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return static_cast<unsigned>((z ^ (z >> 31)) & 0xffffffffu);
}

pagmo::algorithm makeAlgorithm(TaskAlgorithm a, int gens, unsigned seed, const pagmo::bfe& b) {
  const auto g = static_cast<unsigned>(gens);
  switch (a) {
    case TaskAlgorithm::PSO: {
      // Clerc's constriction (omega 0.7298, eta 2.05), the canonical PSO of Eberhart & Kennedy.
      pagmo::pso_gen algo(g, 0.7298, 2.05, 2.05, 0.5, 5u, 2u, 4u, false, seed);
      algo.set_bfe(b);
      return pagmo::algorithm(algo);
    }
    case TaskAlgorithm::NSGA2: {
      pagmo::nsga2 algo(g, 0.95, 10., 0.01, 50., seed);
      algo.set_bfe(b);
      return pagmo::algorithm(algo);
    }
    case TaskAlgorithm::SADE:
      return pagmo::algorithm(pagmo::sade(g, 2u, 1u, 1e-12, 1e-12, false, seed));
    case TaskAlgorithm::SGA:
      return pagmo::algorithm(
          pagmo::sga(g, .90, 1., .02, 1., 2u, "exponential", "polynomial", "tournament", seed));
  }
  throw Error("unknown algorithm");
}

void writeCheckpoint(const std::string& path, const TaskOptimizeOptions& o, int gen,
                     const pagmo::population& pop) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) throw Error("checkpoint: cannot write " + tmp);
    f << fmt::format("# cablekit task population: algorithm {} seed {} generation {} size {}\n",
                     toString(o.algorithm), o.seed, gen, pop.size());
    const auto& X = pop.get_x();
    const auto& F = pop.get_f();
    for (size_t i = 0; i < X.size(); ++i) {
      std::string line;
      for (double v : X[i]) line += fmt::format("{:.17g},", v);
      for (size_t k = 0; k < F[i].size(); ++k)
        line += fmt::format("{:.17g}{}", F[i][k], k + 1 < F[i].size() ? "," : "");
      f << line << '\n';
    }
    if (!f) throw Error("checkpoint: write failed on " + tmp);
  }
  std::rename(tmp.c_str(), path.c_str());
}

/// Reads a checkpoint into pop; returns the generations done.
int readCheckpoint(const std::string& path, const TaskOptimizeOptions& o, pagmo::population& pop) {
  std::ifstream f(path);
  if (!f) throw Error("--resume: cannot open " + path);
  std::string header;
  std::getline(f, header);
  char algo[32] = {};
  unsigned seed = 0;
  int gen = 0;
  size_t size = 0;
  if (std::sscanf(header.c_str(),
                  "# cablekit task population: algorithm %31s seed %u generation %d size %zu", algo,
                  &seed, &gen, &size) != 4)
    throw Error(fmt::format("{}:1: not a cablekit population file (header '{}')", path, header));
  if (std::string(algo) != toString(o.algorithm) || seed != o.seed)
    throw Error(fmt::format(
        "{}:1: the population is from algorithm {} with seed {}; resume with --algorithm {} "
        "--seed {}",
        path, algo, seed, algo, seed));
  const auto nx = pop.get_problem().get_nx(), nf = pop.get_problem().get_nf();
  std::string line;
  int lineNo = 1;
  while (std::getline(f, line)) {
    ++lineNo;
    if (line.empty()) continue;
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      try {
        v.push_back(std::stod(cell));
      } catch (const std::exception&) {
        throw Error(fmt::format("{}:{}: '{}' is not a number", path, lineNo, cell));
      }
    }
    if (v.size() != nx + nf)
      throw Error(fmt::format("{}:{}: {} values, expected {} (design) + {} (fitness)", path, lineNo,
                              v.size(), nx, nf));
    pop.push_back(pagmo::vector_double(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(nx)),
                  pagmo::vector_double(v.begin() + static_cast<std::ptrdiff_t>(nx), v.end()));
  }
  if (pop.size() != size || static_cast<int>(size) != o.population)
    throw Error(fmt::format("{}: {} designs, the header says {} and --population {}", path,
                            pop.size(), size, o.population));
  return gen;
}

}  // namespace

const char* toString(TaskAlgorithm a) {
  switch (a) {
    case TaskAlgorithm::PSO:
      return "pso";
    case TaskAlgorithm::NSGA2:
      return "nsga2";
    case TaskAlgorithm::SADE:
      return "sade";
    case TaskAlgorithm::SGA:
      return "sga";
  }
  return "?";
}

TaskAlgorithm parseTaskAlgorithm(const std::string& s) {
  for (TaskAlgorithm a :
       {TaskAlgorithm::PSO, TaskAlgorithm::NSGA2, TaskAlgorithm::SADE, TaskAlgorithm::SGA})
    if (s == toString(a)) return a;
  throw Error("unknown algorithm '" + s + "': expected pso, nsga2, sade or sga");
}

std::string TaskOptimizeOptions::validate() const {
  if (population < 5 || population > 100000) return "population must be in [5, 100000]";
  if (algorithm == TaskAlgorithm::NSGA2 && population % 4 != 0)
    return fmt::format("NSGA-II needs a population that is a multiple of 4, got {}", population);
  if (spread && (algorithm == TaskAlgorithm::SADE || algorithm == TaskAlgorithm::SGA))
    return fmt::format(
        "{} evaluates one design at a time (pagmo gives it no batch evaluator), so its designs "
        "cannot be spread over processes; use pso or nsga2",
        toString(algorithm));
  if (generations < 0) return "generations must be >= 0";
  if (block < 1) return "block must be >= 1";
  if (threads < 0) return "threads must be >= 0 (0: every core)";
  double s = 0;
  for (double b : weights) {
    if (!(b >= 0 && b <= 1)) return "every weight must be in [0, 1]";
    s += b;
  }
  if (std::abs(s - 1) > 1e-9) return "the weights must sum to 1 (Ennaiem (20))";
  return {};
}

double weightedObjective(const TaskEvaluation& e, const std::array<double, 3>& b) noexcept {
  return b[0] * e.c1 + b[1] * e.c2 + b[2] * e.c3 + e.penalty_tension + e.penalty_angle +
         e.penalty_frame + e.penalty_conditions + e.condition_terms;  // (19) and the conditions
}

TaskOptimizeResult optimizeTask(const TaskEvaluator& ev, const TaskOptimizeOptions& o) {
  if (const std::string v = o.validate(); !v.empty()) throw Error("optimiser options: " + v);
  const auto t0 = std::chrono::steady_clock::now();
  TaskProblem udp{&ev, o.weights, o.algorithm == TaskAlgorithm::NSGA2};
  pagmo::problem prob(udp);
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const pagmo::bfe bfe(ThreadsBfe{o.threads > 0 ? static_cast<unsigned>(o.threads) : hw, o.spread});
  int done = 0;
  pagmo::population pop(prob, 0u, o.seed);
  if (!o.resume.empty()) {
    done = readCheckpoint(o.resume, o, pop);
  } else {
    pop = pagmo::population(prob, bfe, static_cast<pagmo::population::size_type>(o.population),
                            o.seed);
  }
  TaskOptimizeResult r;
  long long evals = 0;
  const double psi = ev.options().penalty;
  auto report = [&](int gen) {
    TaskProgress p;
    p.generation = gen;
    p.generations = o.generations;
    p.evaluations = evals;
    const auto& F = pop.get_f();
    double sum = 0;
    int feas = 0;
    p.best = F.empty() ? 0 : F[0][0];
    for (const auto& f : F) {
      p.best = std::min(p.best, f[0]);
      sum += f[0];
      if (f[0] < psi) ++feas;
    }
    p.mean = F.empty() ? 0 : sum / static_cast<double>(F.size());
    p.feasible_fraction = F.empty() ? 0 : static_cast<double>(feas) / F.size();
    if (udp.multi && !F.empty()) {
      const auto fronts = std::get<0>(pagmo::fast_non_dominated_sorting(F));
      for (auto i : fronts.front())
        if (F[i][0] < psi) ++p.front_size;
    }
    p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.history.push_back(p);
    if (o.progress) o.progress(p);
  };
  if (o.resume.empty()) evals += o.population;
  report(done);
  r.status = TaskOptimizeStatus::Finished;
  while (done < o.generations) {
    if (o.stop && o.stop->load()) {
      r.status = TaskOptimizeStatus::Stopped;
      break;
    }
    const int gens = std::min(o.block, o.generations - done);
    const pagmo::algorithm algo =
        makeAlgorithm(o.algorithm, gens, blockSeed(o.seed, done / o.block), bfe);
    pop = algo.evolve(pop);
    done += gens;
    evals += static_cast<long long>(gens) * o.population;
    if (!o.checkpoint.empty()) writeCheckpoint(o.checkpoint, o, done, pop);
    report(done);
  }
  if (!o.checkpoint.empty() && done == 0) writeCheckpoint(o.checkpoint, o, done, pop);
  r.generations_done = done;
  r.message =
      r.status == TaskOptimizeStatus::Stopped
          ? fmt::format("stopped after {} of {} generations{}", done, o.generations,
                        o.checkpoint.empty() ? "" : "; resume with --resume " + o.checkpoint)
          : fmt::format("{} generations of {} with population {}", done, toString(o.algorithm),
                        o.population);
  // Population and the best design.
  const auto& X = pop.get_x();
  const auto& F = pop.get_f();
  const auto nx = static_cast<Eigen::Index>(prob.get_nx()),
             nf = static_cast<Eigen::Index>(prob.get_nf());
  r.population.resize(static_cast<Eigen::Index>(X.size()), nx);
  r.objectives.resize(static_cast<Eigen::Index>(X.size()), nf);
  size_t best = 0;
  for (size_t i = 0; i < X.size(); ++i) {
    for (Eigen::Index k = 0; k < nx; ++k) r.population(static_cast<Eigen::Index>(i), k) = X[i][k];
    for (Eigen::Index k = 0; k < nf; ++k) r.objectives(static_cast<Eigen::Index>(i), k) = F[i][k];
    const auto score = [&](size_t j) {
      // (14) objectives each carry the penalties: sum beta_k F_k counts them once (20).
      return udp.multi ? o.weights[0] * F[j][0] + o.weights[1] * F[j][1] + o.weights[2] * F[j][2]
                       : F[j][0];
    };
    if (score(i) < score(best)) best = i;
  }
  if (udp.multi && !F.empty()) {
    const auto fronts = std::get<0>(pagmo::fast_non_dominated_sorting(F));
    for (auto i : fronts.front())
      if (F[i][0] < psi) r.front.push_back(static_cast<int>(i));
    std::sort(r.front.begin(), r.front.end());
  }
  if (!X.empty()) {
    r.best = ev.family().repaired(Eigen::Map<const Eigen::VectorXd>(X[best].data(), nx));
    r.evaluation = ev.evaluate(r.best);
  }
  return r;
}

std::vector<WeightMapPoint> weightMap(const TaskEvaluator& ev, double step,
                                      const TaskOptimizeOptions& options,
                                      const std::function<void(int, int)>& cell_done) {
  if (!(step > 0 && step <= 0.5)) throw Error("weight map: step must be in (0, 0.5]");
  const int n = static_cast<int>(std::lround(1.0 / step));
  if (std::abs(n * step - 1.0) > 1e-9) throw Error("weight map: 1 / step must be a whole number");
  std::vector<std::array<double, 3>> cells;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) cells.push_back({i * step, j * step, (n - i - j) * step});
  std::vector<WeightMapPoint> out;
  TaskOptimizeOptions o = options;
  o.checkpoint.clear(), o.resume.clear();
  o.algorithm = TaskAlgorithm::PSO;
  for (size_t c = 0; c < cells.size(); ++c) {
    if (options.stop && options.stop->load()) break;
    o.weights = cells[c];
    o.weights[2] = std::max(0.0, 1.0 - o.weights[0] - o.weights[1]);
    const TaskOptimizeResult r = optimizeTask(ev, o);
    WeightMapPoint p;
    p.weights = o.weights;
    p.design = r.best;
    p.evaluation = r.evaluation;
    p.objective = weightedObjective(r.evaluation, o.weights);
    out.push_back(std::move(p));
    if (cell_done) cell_done(static_cast<int>(c + 1), static_cast<int>(cells.size()));
  }
  return out;
}

}  // namespace cablekit
