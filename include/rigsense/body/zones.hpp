#pragma once
// Zones: named regions of the floor (thesis §6.7). The thesis splits the room at the midpoint
// between two sensors (x threshold = x of the second camera / 2); here a zone is any polygon on the
// floor, and ZoneMap::split_between() builds the thesis's two half-planes (the perpendicular
// bisector of the two sensor positions) as polygons. Points are projected on the floor along `up`:
// floor coordinates (u, v) are the world coordinates along two fixed axes perpendicular to `up`
// (for y-up: u = x, v = z).
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "rigsense/core/errors.hpp"

namespace rigsense::body {

struct Zone {
  std::string name;
  std::vector<Eigen::Vector2d> polygon_uv_m;  ///< floor coordinates, in order (either winding)
};

/// Even-odd (crossing number) test; points on an edge may fall either side.
inline bool polygon_contains(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
  bool inside = false;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

class ZoneMap {
 public:
  /// `up` picks the floor axes: y-up (default) gives (x, z); z-up gives (x, y); else an orthonormal pair.
  explicit ZoneMap(const Eigen::Vector3d& up = Eigen::Vector3d::UnitY()) {
    require(up.allFinite() && up.norm() > 1e-9, "up", "must be a finite non-zero vector");
    const Eigen::Vector3d n = up.normalized();
    if (std::abs(n.y()) > 0.999) {
      u_ = Eigen::Vector3d::UnitX(), v_ = Eigen::Vector3d::UnitZ();
    } else if (std::abs(n.z()) > 0.999) {
      u_ = Eigen::Vector3d::UnitX(), v_ = Eigen::Vector3d::UnitY();
    } else {
      u_ = Eigen::Vector3d::UnitX().cross(n).normalized();
      v_ = n.cross(u_);
    }
  }

  /// Adds a zone; throws InvalidArgument for fewer than 3 vertices, non-finite ones, or a name used.
  void add(const Zone& zone) {
    require(!zone.name.empty(), "zone.name", "must not be empty");
    require(zone.polygon_uv_m.size() >= 3, "zone.polygon", "needs at least 3 vertices, '", zone.name,
            "' has ", zone.polygon_uv_m.size());
    for (const auto& p : zone.polygon_uv_m) require(p.allFinite(), "zone.polygon", "vertices must be finite");
    for (const Zone& z : zones_) require(z.name != zone.name, "zone.name", "'", zone.name, "' is used twice");
    zones_.push_back(zone);
  }

  /// The thesis's split: two zones, each the half of a square of side 2 × extent_m around the
  /// midpoint that is nearer to its sensor (world positions, e.g. world_from_sensor translations).
  static ZoneMap split_between(const std::string& name_a, const Eigen::Vector3d& sensor_a_in_world,
                               const std::string& name_b, const Eigen::Vector3d& sensor_b_in_world,
                               const Eigen::Vector3d& up = Eigen::Vector3d::UnitY(),
                               double extent_m = 100.0) {
    ZoneMap map(up);
    const Eigen::Vector2d a = map.floor_uv(sensor_a_in_world), b = map.floor_uv(sensor_b_in_world);
    require((a - b).norm() > 1e-6, "sensor_b_in_world", "must differ from sensor_a_in_world on the floor");
    const Eigen::Vector2d mid = 0.5 * (a + b), along = (b - a).normalized(), across(-along.y(), along.x());
    const double e = extent_m;
    map.add(
        {name_a,
         {mid + e * across, mid + e * across - e * along, mid - e * across - e * along, mid - e * across}});
    map.add(
        {name_b,
         {mid + e * across, mid - e * across, mid - e * across + e * along, mid + e * across + e * along}});
    return map;
  }

  Eigen::Vector2d floor_uv(const Eigen::Vector3d& point_in_world) const {
    return Eigen::Vector2d(u_.dot(point_in_world), v_.dot(point_in_world));
  }
  /// Index of the first zone containing the point's floor projection, or nullopt.
  std::optional<int> zone_of(const Eigen::Vector3d& point_in_world) const {
    if (!point_in_world.allFinite()) return std::nullopt;
    const Eigen::Vector2d p = floor_uv(point_in_world);
    for (std::size_t i = 0; i < zones_.size(); ++i) {
      if (polygon_contains(zones_[i].polygon_uv_m, p)) return int(i);
    }
    return std::nullopt;
  }
  /// The zone's name, or `outside` when none contains the point.
  std::string zone_name(const Eigen::Vector3d& point_in_world, const std::string& outside = "outside") const {
    const auto index = zone_of(point_in_world);
    return index ? zones_[std::size_t(*index)].name : outside;
  }
  const std::vector<Zone>& zones() const { return zones_; }

 private:
  Eigen::Vector3d u_, v_;
  std::vector<Zone> zones_;
};

}  // namespace rigsense::body
