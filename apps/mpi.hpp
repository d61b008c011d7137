// --mpi of cablekit workspace, compare and design task: work split across the ranks of mpirun.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "cablekit/workspace/grid.hpp"

namespace cablekit::cli {

/// MPI_Init/MPI_Finalize around a --mpi run; throws cablekit::Error in a build without MPI.
struct MpiSession {
  explicit MpiSession(bool on);
  ~MpiSession();
  /// Runs the command; an error on one of several ranks ends them all (MPI_Abort, exit code 2),
  /// since the others may be waiting for it in a collective call, after printing it.
  int run(const std::function<int()>& command) const;
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

 private:
  bool on_;
};

/// This process's rank and the number of ranks (0 and 1 outside a --mpi run).
std::pair<int, int> mpiRankSize();

/// Seconds a share took: computing it, waiting for the slowest rank (measured by a barrier, only
/// with CABLEKIT_MPI_TIMING) and in the MPI call that gathered it.
struct MpiShareTime {
  double compute = 0.0, wait = 0.0, communicate = 0.0;
  MpiShareTime& operator+=(const MpiShareTime& t);
};

/// n items of `width` doubles each split across the ranks (gridShare): compute(first, count)
/// fills this rank's rows of the n * width values it returns, then the rows are gathered there on
/// rank 0, or on every rank with to_all. Every rank must call it with the same n and width.
MpiShareTime shareAcrossRanks(int n, int width, const std::function<double*(int, int)>& compute,
                              bool to_all);

/// evaluateGrid split across the ranks, one thread each; rank 0 gets every value, bit for bit
/// the single-process ones. Returns false on the other ranks. CABLEKIT_MPI_TIMING: times on stderr.
bool evaluateGridAcrossRanks(const RobotModel& model, const GridSpec& spec,
                             const std::vector<std::string>& names, const PoseFunction& f,
                             GridResult& result);

/// True when CABLEKIT_MPI_TIMING is set.
bool mpiTiming();

}  // namespace cablekit::cli
