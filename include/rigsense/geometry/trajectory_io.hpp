#pragma once
// Readers for the two camera-trajectory formats the RGB-D data sets use. Both give
// world_from_cam (P_world = R P_cam + t, report 001 eq 5-3's direction).
//   TUM / slambook2: one line per frame "tx ty tz qx qy qz qw" (a leading timestamp column is
//                    accepted when the line has 8 numbers); '#' comments skipped.
//   Redwood .log (Open3D): "id id id" then the 4 rows of a 4x4 matrix, per frame.
#include <string>
#include <vector>

#include "rigsense/geometry/rigid_transform.hpp"

namespace rigsense::geometry {

/// Throws FileError naming the file and line on anything malformed.
std::vector<RigidTransform<double>> read_tum_trajectory(const std::string& path);
std::vector<RigidTransform<double>> read_redwood_trajectory(const std::string& path);

}  // namespace rigsense::geometry
