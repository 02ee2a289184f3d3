#pragma once
// The PnP solvers whose float and double instances rigsense_base compiles once, one scalar type
// per translation unit (pose_solvers_double.cpp, pose_solvers_float.cpp) so the two build in
// parallel: each instance costs 2-25 s of compiler front end (Eigen's eigen-solvers and
// decompositions), and the tests, the bindings, the head pose and the runner all call them.
// Targets that link rigsense_base see RIGSENSE_PREBUILT_POSE_SOLVERS and so the headers' extern
// declarations; a header-only user (rigsense::rigsense alone) instantiates them implicitly.
// A solver added here needs its RIGSENSE_INSTANCE_ macro and extern block in its own header.
#include "rigsense/geometry/epnp.hpp"
#include "rigsense/geometry/p3p.hpp"
#include "rigsense/geometry/pnp_refine.hpp"
#include "rigsense/geometry/pnp_resampled.hpp"
#include "rigsense/geometry/pnp_robust.hpp"
#include "rigsense/geometry/posit.hpp"

#define RIGSENSE_POSE_SOLVER_INSTANCES(S) \
  RIGSENSE_INSTANCE_EPNP(S);              \
  RIGSENSE_INSTANCE_P3P(S);               \
  RIGSENSE_INSTANCE_P3P_GRUNERT(S);       \
  RIGSENSE_INSTANCE_REFINE_POSE(S);       \
  RIGSENSE_INSTANCE_PNP_RESAMPLED(S);     \
  RIGSENSE_INSTANCE_PNP_ROBUST(S);        \
  RIGSENSE_INSTANCE_POSIT(S)
