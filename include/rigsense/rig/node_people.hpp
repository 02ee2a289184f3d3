#pragma once
// What a node tells the fuser of the people it tracks (topic /rigsense/node/<id>/people): the
// vector [N, then per person: id, is_child (0/1), the 10 upper-body joints' x, y, z], metres,
// world frame, NaN where a joint is not usable. The person ids are the node's own; the fuser
// tracks people across nodes with ids of its own.
#include <vector>

#include "rigsense/world/entries.hpp"

namespace rigsense::rig {

inline constexpr int kNodePersonValues = 2 + 3 * world::kJointCount;

/// The people seen now (world::Person::unseen_s 0): a person the node's tracker keeps while hidden
/// is no observation, and the fuser's own tracker keeps it the same way.
std::vector<double> encode_node_people(const std::vector<world::Person>& people);
inline constexpr double kMaxJointDistanceM = 1000;  ///< farther from the world origin: unusable (NaN)

/// Throws InvalidArgument("people: ...") when the vector is not [N, N x 32 values] or an id is not
/// an integer; a joint that is not finite or is more than kMaxJointDistanceM from the origin comes
/// back NaN (unusable); is_child is 1 only for exactly 1.
std::vector<world::Person> decode_node_people(const std::vector<double>& vector);

}  // namespace rigsense::rig
