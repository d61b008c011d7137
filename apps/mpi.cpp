// --mpi: the ranks of mpirun share grids and design batches (apps/mpi.hpp).
#include "mpi.hpp"

#ifdef CABLEKIT_HAVE_MPI
#include <mpi.h>
#endif

#include <cstdio>
#include <cstdlib>

#include "cablekit/error.hpp"
#include "cablekit/workspace/grid_range.hpp"

namespace cablekit::cli {

MpiSession::MpiSession(bool on) : on_(on) {
#ifdef CABLEKIT_HAVE_MPI
  if (on_) MPI_Init(nullptr, nullptr);
#else
  if (on_)
    throw Error("--mpi: this cablekit was built without MPI (configure with -DCABLEKIT_MPI=ON)");
#endif
}

MpiSession::~MpiSession() {
#ifdef CABLEKIT_HAVE_MPI
  if (on_) MPI_Finalize();
#endif
}

int MpiSession::run(const std::function<int()>& command) const {
  try {
    return command();
  } catch (const std::exception& e) {
    const auto [rank, size] = mpiRankSize();
    if (on_ && size > 1) {
      std::fprintf(stderr, "cablekit: error (rank %d of %d): %s\n", rank, size, e.what());
#ifdef CABLEKIT_HAVE_MPI
      MPI_Abort(MPI_COMM_WORLD, 2);
#endif
    }
    throw;
  }
}

std::pair<int, int> mpiRankSize() {
  int rank = 0, size = 1;
#ifdef CABLEKIT_HAVE_MPI
  int up = 0, down = 0;
  MPI_Initialized(&up);
  MPI_Finalized(&down);
  if (up && !down) {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
  }
#endif
  return {rank, size};
}

MpiShareTime& MpiShareTime::operator+=(const MpiShareTime& t) {
  compute += t.compute, wait += t.wait, communicate += t.communicate;
  return *this;
}

bool mpiTiming() {
  return std::getenv("CABLEKIT_MPI_TIMING") != nullptr;
}

MpiShareTime shareAcrossRanks(int n, int width, const std::function<double*(int, int)>& compute,
                              bool to_all) {
#ifdef CABLEKIT_HAVE_MPI
  const auto [rank, size] = mpiRankSize();
  MpiShareTime t;
  const double t0 = MPI_Wtime();
  const auto [first, count] = gridShare(n, rank, size);
  double* values = compute(first, count);
  const double t1 = MPI_Wtime();
  // Time in the gather = waiting for the slowest rank + the transfer: the barrier tells them apart.
  if (mpiTiming()) MPI_Barrier(MPI_COMM_WORLD);
  const double t2 = MPI_Wtime();
  std::vector<int> counts(static_cast<size_t>(size)), displs(static_cast<size_t>(size));
  for (int k = 0; k < size; ++k) {
    const auto [f, c] = gridShare(n, k, size);
    counts[static_cast<size_t>(k)] = c * width;
    displs[static_cast<size_t>(k)] = f * width;
  }
  // Each rank's rows are already in place in values: gathered in place.
  if (to_all) {
    MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, values, counts.data(), displs.data(),
                   MPI_DOUBLE, MPI_COMM_WORLD);
  } else if (rank == 0) {
    MPI_Gatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, values, counts.data(), displs.data(),
                MPI_DOUBLE, 0, MPI_COMM_WORLD);
  } else {
    MPI_Gatherv(values + static_cast<size_t>(first) * static_cast<size_t>(width), count * width,
                MPI_DOUBLE, nullptr, nullptr, nullptr, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  }
  t.compute = t1 - t0;
  t.wait = t2 - t1;
  t.communicate = MPI_Wtime() - t2;
  return t;
#else
  (void)n, (void)width, (void)compute, (void)to_all;
  throw Error("--mpi: this cablekit was built without MPI (configure with -DCABLEKIT_MPI=ON)");
#endif
}

bool evaluateGridAcrossRanks(const RobotModel& model, const GridSpec& spec,
                             const std::vector<std::string>& names, const PoseFunction& f,
                             GridResult& result) {
  GridOptions o;
  o.threads = 1;
  int mine = 0;
  const MpiShareTime t = shareAcrossRanks(
      spec.size(), static_cast<int>(names.size()),
      [&](int first, int count) {
        result = evaluateGridRange(model, spec, names, f, first, count, o);
        mine = count;
        return result.values.data();
      },
      false);
  const auto [rank, size] = mpiRankSize();
  if (mpiTiming())
    std::fprintf(stderr, "mpi rank %d/%d: %d points, compute %.6f s, wait %.6f s, gather %.6f s\n",
                 rank, size, mine, t.compute, t.wait, t.communicate);
  return rank == 0;
}

}  // namespace cablekit::cli
