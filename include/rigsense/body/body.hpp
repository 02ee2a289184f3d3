#pragma once
// Everything of rigsense::body (include/rigsense/body/, docs/body.md).
#include "rigsense/body/features.hpp"
#include "rigsense/body/fusion.hpp"
#include "rigsense/body/joint_history.hpp"
#include "rigsense/body/joint_sets.hpp"
#include "rigsense/body/posture.hpp"
#include "rigsense/body/skeleton.hpp"
#include "rigsense/body/skeleton_io.hpp"
#include "rigsense/body/time_accounting.hpp"
#include "rigsense/body/wave.hpp"
#include "rigsense/body/zones.hpp"
