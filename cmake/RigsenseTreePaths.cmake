# rigsense_test_tree_paths: the configured folders (data, reference oracles, the source tree) that
# the tests and the benchmarks read (tests/support/tree_paths.hpp), compiled into this one file:
# a -D with an absolute path on every test compile made each clone at another path miss ccache
# for all of them.
include_guard(GLOBAL)
add_library(rigsense_test_tree_paths STATIC "${PROJECT_SOURCE_DIR}/tests/support/tree_paths.cpp")
target_compile_definitions(rigsense_test_tree_paths PRIVATE
  RIGSENSE_DEFAULT_DATA_DIR="${RIGSENSE_DATA_DIR}"
  RIGSENSE_DEFAULT_REFERENCE_DIR="${RIGSENSE_REFERENCE_DIR}"
  RIGSENSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
