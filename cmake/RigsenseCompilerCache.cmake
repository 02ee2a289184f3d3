# ccache, when it is installed (scripts/packages.txt lists it), launches every compile: a second
# build of the same tree (another fresh build directory, a second scripts/test) takes its objects
# from the cache (~/.cache/ccache, or $CCACHE_DIR). Each build type and sanitizer hashes apart
# (other flags). RIGSENSE_CCACHE=OFF, or a CMAKE_CXX_COMPILER_LAUNCHER of one's own, turns it off.
#   pch_defines,time_macros: what ccache needs to cache the tests' precompiled header and the
#     compiles that use it (tests/CMakeLists.txt); without it every test compile is a miss.
#   CCACHE_BASEDIR: paths inside the source tree hash relative to it, so another clone's build
#     (at another path) can hit too where no absolute path is compiled in.
#   CCACHE_NOHASHDIR + -ffile-prefix-map: a compile with debug info (the sanitizer builds' -g1,
#     RelWithDebInfo) hashes its working directory unless the debug info names no absolute path;
#     without them a second fresh clone's ASan build missed nearly every object (367 s against
#     17 s for its Release build). The debug info then names sources from the tree's root (./src/...).
#     The map covers __FILE__ too (-ffile-prefix-map is -fdebug- and -fmacro-prefix-map): a unity
#     batch includes its files by absolute path, and every GoogleTest TEST() expands __FILE__, so
#     with the debug map alone a clone at another path missed every test object.
option(RIGSENSE_CCACHE "Compile through ccache when it is installed" ON)
if(RIGSENSE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(RIGSENSE_CCACHE_PROGRAM ccache)
  if(RIGSENSE_CCACHE_PROGRAM)
    set(_rigsense_launcher env CCACHE_SLOPPINESS=pch_defines,time_macros CCACHE_NOHASHDIR=1
                               "CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}" "${RIGSENSE_CCACHE_PROGRAM}")
    set(CMAKE_CXX_COMPILER_LAUNCHER ${_rigsense_launcher})
    set(CMAKE_C_COMPILER_LAUNCHER ${_rigsense_launcher})
    add_compile_options("-ffile-prefix-map=${PROJECT_SOURCE_DIR}=.")
    message(STATUS "rigsense: compiling through ${RIGSENSE_CCACHE_PROGRAM}")
  endif()
endif()
