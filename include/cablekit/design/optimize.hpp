// Optimisers for task-based design (pagmo2): PSO on the penalised weighted sum (18)-(19), NSGA-II
// for the Pareto front of (14), the weight map of Ennaiem Fig. 8 (docs/task-design.md).
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "cablekit/design/task.hpp"

namespace cablekit {

/// Which pagmo2 algorithm runs.
enum class TaskAlgorithm {
  PSO,    ///< Generational particle swarm (pagmo pso_gen), Ennaiem Sec. 3.2 (population 100).
  NSGA2,  ///< Multi-objective (14): C_k + penalties, k = 1..3 (population a multiple of 4).
  SADE,   ///< Self-adaptive differential evolution (jDE).
  SGA,    ///< Simple genetic algorithm.
};
/// "pso", "nsga2", "sade", "sga".
const char* toString(TaskAlgorithm a);
/// Parses the names of toString; throws cablekit::Error listing them when unknown.
TaskAlgorithm parseTaskAlgorithm(const std::string& s);

/// Progress after a block of generations.
struct TaskProgress {
  int generation = 0;            ///< Generations done.
  int generations = 0;           ///< Of the run.
  long long evaluations = 0;     ///< Designs evaluated so far (this run, resumed ones excluded).
  double best = 0.0;             ///< Best F (PSO etc.) or best C1 + penalties (NSGA-II).
  double mean = 0.0;             ///< Mean of the first objective over the population.
  double feasible_fraction = 0;  ///< Share of the population without penalty.
  int front_size = 0;            ///< NSGA-II: feasible non-dominated designs.
  double seconds = 0.0;          ///< Wall time since the start of this run.
};

/// Spreads a batch of n designs over processes: calls evaluate(first, count) for this process's
/// share, which writes those designs' fitness rows (width values each) into out (n * width), and
/// fills the other rows of out with the other processes' (`cablekit design task --mpi`).
using TaskBatchSpread = std::function<void(int n, int width, double* out,
                                           const std::function<void(int, int)>& evaluate)>;

/// Options of optimizeTask (defaults: Ennaiem Table 1 and Sec. 3.2, 200 generations).
struct TaskOptimizeOptions {
  TaskAlgorithm algorithm = TaskAlgorithm::PSO;
  int population = 100;    ///< Table 1.
  int generations = 200;   ///< Issue 4's reference run.
  unsigned seed = 1;       ///< Same seed, options and task: same result (any thread count).
  int threads = 0;         ///< Evaluation threads; 0: every core.
  int block = 10;          ///< Generations between progress reports and checkpoints.
  std::string checkpoint;  ///< Population file written after every block ("" = none).
  std::string resume;      ///< Population file to continue from ("" = fresh start).
  std::array<double, 3> weights{0.45, 0.45, 0.1};     ///< beta of (19) for the mono-objective runs.
  std::function<void(const TaskProgress&)> progress;  ///< Called after every block.
  const std::atomic<bool>* stop = nullptr;            ///< Set to stop after the current block.
  TaskBatchSpread spread;  ///< PSO, NSGA-II: batches spread over processes (empty: all here).
  /// Empty when valid, otherwise what is wrong.
  std::string validate() const;
};

/// How a run ended.
enum class TaskOptimizeStatus {
  Finished,  ///< All generations done.
  Stopped,   ///< Stopped by the flag; the checkpoint holds the population to resume from.
};

/// One row of the run history (after every block).
using TaskHistory = std::vector<TaskProgress>;

/// Result of optimizeTask.
struct TaskOptimizeResult {
  TaskOptimizeStatus status = TaskOptimizeStatus::Finished;
  std::string message;
  Eigen::VectorXd best;       ///< Best design (frame projection applied), SI.
  TaskEvaluation evaluation;  ///< Its evaluation with the run's weights.
  TaskHistory history;
  Eigen::MatrixXd population;  ///< Final decision vectors, one per row.
  Eigen::MatrixXd objectives;  ///< Their fitness vectors, one per row.
  std::vector<int> front;      ///< NSGA-II: rows of the feasible first non-dominated front.
  int generations_done = 0;    ///< Including resumed ones.
};

/// Runs the algorithm on the task (F of (19), or (14) for NSGA-II). Throws cablekit::Error on
/// invalid options or an unreadable resume file.
TaskOptimizeResult optimizeTask(const TaskEvaluator& evaluator, const TaskOptimizeOptions& options);

/// F of (19) for other weights from an evaluation (penalties included).
double weightedObjective(const TaskEvaluation& e, const std::array<double, 3>& weights) noexcept;

/// One cell of the weight map of Ennaiem Fig. 8.
struct WeightMapPoint {
  std::array<double, 3> weights{};  ///< beta1, beta2, beta3 = 1 - beta1 - beta2.
  Eigen::VectorXd design;
  TaskEvaluation evaluation;
  double objective = 0.0;  ///< F with these weights.
};
/// PSO runs for every (beta1, beta2) on a grid of `step` with beta3 = 1 - beta1 - beta2 >= 0
/// (Fig. 8); options.weights and options.checkpoint/resume are ignored.
std::vector<WeightMapPoint> weightMap(const TaskEvaluator& evaluator, double step,
                                      const TaskOptimizeOptions& options,
                                      const std::function<void(int, int)>& cell_done = {});

}  // namespace cablekit
