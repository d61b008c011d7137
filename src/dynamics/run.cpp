// Multi-rate simulation loop (docs/dynamics.md, "Runner").
#include "cablekit/dynamics/run.hpp"

#include <cmath>
#include <sstream>
#include <utility>

#include "cablekit/error.hpp"

namespace cablekit {

std::string RunOptions::validate(double h) const {
  std::ostringstream e;
  if (!(std::isfinite(control_period) && control_period > 0)) {
    e << "control_period must be finite and > 0 (s)";
    return e.str();
  }
  const double ratio = control_period / h;
  if (ratio < 0.5 || std::abs(ratio - std::round(ratio)) > 1e-6 * ratio)
    e << "control_period " << control_period << " s must be a whole multiple of the physics step "
      << h << " s";
  return e.str();
}

Runner::Runner(Simulator& sim, RunOptions run, SensorOptions sensors, HandOptions hand)
    : sim_(sim), opt_(run), sensors_(sim.model(), sensors), hand_(sim.model(), std::move(hand)) {
  if (const std::string err = opt_.validate(sim.options().time_step); !err.empty())
    throw Error("run options for robot '" + sim.model().name() + "': " + err);
  steps_per_cycle_ = static_cast<int>(std::lround(opt_.control_period / sim.options().time_step));
  const int n = sim.model().numCables();
  command_.value.setZero(n);
  command_.block.resize(0);  // the block axes hold their set-points until commanded
  applied_ = command_;
  w_hand_.setZero(sim.model().dof());
  sensors_.sample(sim_, readings_);  // sizes the readings
  sensors_.reset();
}

}  // namespace cablekit
