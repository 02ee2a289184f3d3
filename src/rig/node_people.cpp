#include "rigsense/rig/node_people.hpp"

#include <cmath>
#include <string>

#include "rigsense/core/errors.hpp"

namespace rigsense::rig {

std::vector<double> encode_node_people(const std::vector<world::Person>& people) {
  std::vector<double> vector;
  vector.reserve(1 + people.size() * std::size_t(kNodePersonValues));
  vector.push_back(0);
  for (const auto& p : people) {
    if (p.unseen_s > 0) continue;
    vector[0] += 1;
    vector.push_back(double(p.id));
    vector.push_back(p.is_child ? 1.0 : 0.0);
    for (const auto& joint : p.skeleton_in_world.joints) {
      for (int c = 0; c < 3; ++c) vector.push_back(joint(c));
    }
  }
  return vector;
}

std::vector<world::Person> decode_node_people(const std::vector<double>& vector) {
  require(!vector.empty() && std::isfinite(vector[0]) && vector[0] >= 0 && vector[0] == std::floor(vector[0]),
          "people", "the first value must be the count of people");
  const auto count = std::size_t(vector[0]);
  require(vector.size() == 1 + count * std::size_t(kNodePersonValues), "people", "holds ", vector.size(),
          " values; ", count, " people need ", 1 + count * std::size_t(kNodePersonValues));
  std::vector<world::Person> people(count);
  for (std::size_t k = 0; k < count; ++k) {
    const double* v = vector.data() + 1 + k * std::size_t(kNodePersonValues);
    world::Person& p = people[k];
    // The id is an integer a node's tracker gave (from 1); anything else is no person of ours.
    require(std::isfinite(v[0]) && v[0] == std::floor(v[0]) && std::abs(v[0]) <= 1e9, "people", "person ", k,
            ": the id must be an integer, got ", v[0]);
    p.id = int(v[0]);
    p.is_child = v[1] == 1;
    p.skeleton_in_world.id = p.id;
    p.skeleton_in_world.tracked = true;
    for (int j = 0; j < world::kJointCount; ++j) {
      Eigen::Vector3d joint(v[2 + 3 * j], v[3 + 3 * j], v[4 + 3 * j]);
      // A joint not finite, or farther than any room (1e300 from a broken node), is unusable.
      if (!joint.allFinite() || joint.cwiseAbs().maxCoeff() > kMaxJointDistanceM)
        joint.setConstant(std::nan(""));
      p.skeleton_in_world.joints[std::size_t(j)] = joint;
    }
  }
  return people;
}

}  // namespace rigsense::rig
