#include "tree_paths.hpp"

namespace rigsense::testing {

const char* default_data_dir() { return RIGSENSE_DEFAULT_DATA_DIR; }
const char* default_reference_dir() { return RIGSENSE_DEFAULT_REFERENCE_DIR; }
const char* source_dir() { return RIGSENSE_SOURCE_DIR; }

}  // namespace rigsense::testing
