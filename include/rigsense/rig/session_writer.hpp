#pragma once
// Kept for source compatibility (rigsense::rig names); new code includes rigsense/world/session_writer.hpp.
#include "rigsense/rig/session.hpp"
#include "rigsense/world/session_writer.hpp"

namespace rigsense::rig {

using world::SessionWriter;
using world::SessionWriterOptions;

}  // namespace rigsense::rig
