#pragma once
// The folders the tests read from, as configured (tests/CMakeLists.txt). They are compiled into
// tree_paths.cpp alone: a test compile with an absolute path in it (a -D value) hashes apart in
// ccache for every clone at another path, so only this one file misses there.
namespace rigsense::testing {

/// ../shared/data as configured; RIGSENSE_DATA overrides it (data_path.hpp).
const char* default_data_dir();
/// ../shared/reference as configured; RIGSENSE_REFERENCE overrides it (data_path.hpp).
const char* default_reference_dir();
/// The source tree's root (examples/, models/).
const char* source_dir();

}  // namespace rigsense::testing
