# One Google Benchmark program per bench/bench_<kernel>.cpp, with the peer in the same binary;
# bench/support/ratios.hpp prints the ours/peer ratios after the run.
find_package(benchmark REQUIRED)
include(RigsenseTreePaths)  # the data folders, as the tests read them (tests/support/data_path.hpp)
file(GLOB RIGSENSE_BENCHES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp")
foreach(bench_source IN LISTS RIGSENSE_BENCHES)
  get_filename_component(name "${bench_source}" NAME_WE)
  add_executable(${name} "${bench_source}")
  # bench_<module>_<kernel>: links its module's library
  string(REGEX REPLACE "^bench_([a-z0-9]+)_.*$" "\\1" module "${name}")
  rigsense_link_module(${name} ${module})
  target_link_libraries(${name} PRIVATE benchmark::benchmark)
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/support" "${PROJECT_SOURCE_DIR}/tests/support")
  target_link_libraries(${name} PRIVATE rigsense_test_tree_paths)
endforeach()
# rigsense-extract's --body rows (BM_ExtractVideoBody) run the body module's PoseEstimator too.
if(TARGET bench_face_extract)
  rigsense_link_module(bench_face_extract body)
endif()
# The face front end's dlib comparison, when Debian's libdlib-dev is there (optional: scripts/setup
# does not install it).
find_package(dlib QUIET)
if(TARGET bench_face_dlib AND TARGET dlib::dlib)
  target_link_libraries(bench_face_dlib PRIVATE dlib::dlib)
  target_compile_definitions(bench_face_dlib PRIVATE RIGSENSE_HAVE_DLIB=1)
endif()
# The speaker benchmark's peer is sphinxbase's MFCC front end (pocketsphinx's), when it is there.
if(TARGET bench_audio_speaker AND POCKETSPHINX_FOUND)
  target_sources(bench_audio_speaker PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/support/sphinxbase_mfcc_peer.cpp")
  target_include_directories(bench_audio_speaker PRIVATE ${POCKETSPHINX_INCLUDE_DIRS})
  target_link_libraries(bench_audio_speaker PRIVATE ${POCKETSPHINX_LINK_LIBRARIES})
  target_compile_definitions(bench_audio_speaker PRIVATE RIGSENSE_HAVE_POCKETSPHINX=1)
endif()
