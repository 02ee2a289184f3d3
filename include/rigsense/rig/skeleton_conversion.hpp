#pragma once
// Between the world state's skeleton (world/skeleton.hpp: 10 joints, NaN where unknown) and the
// body kernels' upper-body skeleton (body/skeleton.hpp: the same joint order, with usability).
// The skeleton module, the fuser and the tests share them.
#include "rigsense/body/skeleton.hpp"
#include "rigsense/world/skeleton.hpp"

namespace rigsense::rig {

/// The body kernels' upper-body skeleton of a world skeleton (finite joints only).
body::Skeleton to_body_skeleton(const world::Skeleton& skeleton, double timestamp_s);

/// The world skeleton of a body skeleton (NaN joints where not usable; tracked if any is usable).
world::Skeleton to_world_skeleton(const body::Skeleton& skeleton);

}  // namespace rigsense::rig
