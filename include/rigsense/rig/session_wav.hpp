#pragma once
// Kept for source compatibility (rigsense::rig names); new code includes rigsense/world/session_wav.hpp.
#include "rigsense/world/session_wav.hpp"

namespace rigsense::rig {

using world::read_wav;
using world::read_wav_info;
using world::WavBlockReader;
using world::WavInfo;
using world::WavWriter;

}  // namespace rigsense::rig
