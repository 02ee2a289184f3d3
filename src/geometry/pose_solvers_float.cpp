// The float instances of the PnP solvers, compiled once here rather than in every translation unit
// that calls them: each costs 2-25 s of compiler front end (Eigen's eigen-solvers and
// decompositions), and the tests, the bindings, the head pose and the runner all call them.
// Targets that link rigsense_base see RIGSENSE_PREBUILT_POSE_SOLVERS and so the headers' extern
// declarations; a header-only user (rigsense::rigsense alone) instantiates them implicitly.
#include "rigsense/geometry/epnp.hpp"
#include "rigsense/geometry/p3p.hpp"
#include "rigsense/geometry/pnp_refine.hpp"
#include "rigsense/geometry/pnp_resampled.hpp"
#include "rigsense/geometry/pnp_robust.hpp"
#include "rigsense/geometry/posit.hpp"

namespace rigsense::geometry {
RIGSENSE_INSTANCE_EPNP(float);
RIGSENSE_INSTANCE_P3P(float);
RIGSENSE_INSTANCE_P3P_GRUNERT(float);
RIGSENSE_INSTANCE_REFINE_POSE(float);
RIGSENSE_INSTANCE_PNP_RESAMPLED(float);
RIGSENSE_INSTANCE_PNP_ROBUST(float);
RIGSENSE_INSTANCE_POSIT(float);
}  // namespace rigsense::geometry
