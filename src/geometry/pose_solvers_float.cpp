// The float instances of the PnP solvers (the list and why: pose_solver_instances.hpp).
#include "pose_solver_instances.hpp"

namespace rigsense::geometry {
RIGSENSE_POSE_SOLVER_INSTANCES(float);
}  // namespace rigsense::geometry
