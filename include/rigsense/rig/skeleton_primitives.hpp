#pragma once
// The skeleton-driven primitives, written from one skeleton in the world frame by the body
// kernels (include/rigsense/body/features.hpp, wave.hpp): F2 getArmAngle (degrees), F3 getBody,
// F4 getBodyPose (10 joints x 3), F9 getHands, F20 identifyTrajectory (waving: 1), F24 trackHand
// (the right hand, the one the seed's waving uses). The skeleton module and the fuser share it.
#include <string>
#include <vector>

#include "rigsense/body/wave.hpp"
#include "rigsense/rig/primitive_board.hpp"
#include "rigsense/world/skeleton.hpp"

namespace rigsense::rig {

/// The body kernels' upper-body skeleton from the world-state type (same joint order).
body::Skeleton to_body_skeleton(const world::Skeleton& skeleton, double timestamp_s);

/// Writes F2, F3, F4, F9, F20, F24 for `skeleton_in_world` (tracked or not) at `timestamp_s`.
void write_skeleton_primitives(const body::Skeleton& skeleton_in_world, double timestamp_s,
                               const std::vector<std::string>& sensors, body::WaveDetector& waving,
                               const Eigen::Vector3d& world_up, PrimitiveBoard& board);

/// Marks those primitives invalid (no skeleton, or its sensors are down), saying why.
void invalidate_skeleton_primitives(double timestamp_s, const std::string& why,
                                    const std::vector<std::string>& sensors, PrimitiveBoard& board);

}  // namespace rigsense::rig
