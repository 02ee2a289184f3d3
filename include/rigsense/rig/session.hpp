#pragma once
// Kept for source compatibility (rigsense::rig names); new code includes rigsense/world/session.hpp.
// Not [[deprecated]]: C++17 cannot put it on a using-declaration, only on copies (aliases, wrappers).
#include "rigsense/world/session.hpp"

namespace rigsense::rig {

using world::kSessionFormatName;
using world::kSessionFormatVersion;
using world::kSessionManifest;

using world::AudioClip;
using world::AudioInfo;
using world::FrameEntry;
using world::LogRow;
using world::Session;
using world::SessionIssue;
using world::SessionReadOptions;
using world::SessionSkeletonSample;
using SkeletonSample = world::SessionSkeletonSample;  ///< its name before the move
using world::Stream;
using world::StreamKind;

using world::open_session;
using world::read_audio;
using world::read_colour;
using world::read_depth;
using world::stream_kind_from_string;
using world::stream_name;
using world::to_string;

}  // namespace rigsense::rig
