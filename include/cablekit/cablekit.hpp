// Umbrella header: the whole public API of cablekit.
#pragma once

#include "cablekit/design/adaptive.hpp"
#include "cablekit/error.hpp"
#include "cablekit/indices/indices.hpp"
#include "cablekit/indices/power.hpp"
#include "cablekit/kinematics/blocks.hpp"
#include "cablekit/kinematics/elongation.hpp"
#include "cablekit/kinematics/forward.hpp"
#include "cablekit/kinematics/inverse.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/model/robot_model.hpp"
#include "cablekit/statics/tension_distribution.hpp"
#include "cablekit/statics/wrench_closure.hpp"
#include "cablekit/statics/wrench_set.hpp"
#include "cablekit/types.hpp"
#include "cablekit/workspace/comparison.hpp"
#include "cablekit/workspace/grid.hpp"
