# The compiled parts, one static library per module, so a module that does not build does not
# stop the others (and a test links only what it uses):
#   rigsense_base      src/core + src/geometry (everything else builds on it)
#   rigsense_<module>  src/<module>/*.cpp, linking rigsense_base and the modules it names in
#                      RIGSENSE_MODULE_DEPENDS_<module> below
#   rigsense::all      an umbrella over all of them (what apps and installed consumers link;
#                      rigsense::core, its earlier name, is an alias of it)
# Private C libraries (libsvm, FLANN, ZeroMQ, pocketsphinx, ...) link by path to the module that
# uses them (cmake/RigsenseDependencies.cmake); the definitions RIGSENSE_HAVE_<NAME> are visible
# to every module's sources.

# RIGSENSE_UNITY_BUILD=ON compiles each module library's sources in unity batches of
# RIGSENSE_UNITY_BATCH_SIZE files (0: one batch, the whole module). The default is one batch: the
# headers, Eigen's instances and the inline code a module's files share are then compiled once.
# scripts/test's Release build took 487 CPU-s and 248 s, against 496 and 253 with batches of 16
# and 554 and 268-293 with batches of 8 (its face and rig libraries: 7 batches, 137 CPU-s; 4
# batches, 105); both cores stay busy to its end.
option(RIGSENSE_UNITY_BUILD "Compile the module libraries in unity batches" OFF)
set(RIGSENSE_UNITY_BATCH_SIZE 0 CACHE STRING "Sources per unity batch, 0 for one batch a module (RIGSENSE_UNITY_BUILD)")
function(rigsense_unity target)
  if(RIGSENSE_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${RIGSENSE_UNITY_BATCH_SIZE})
  endif()
endfunction()

# Modules whose compiled code uses another module's compiled code say so here.
set(RIGSENSE_MODULE_DEPENDS_world "")
set(RIGSENSE_MODULE_DEPENDS_rig "world;face;audio;body;tracking")

function(rigsense_add_module_library module)
  file(GLOB sources CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/src/${module}/*.cpp")
  if(NOT sources)
    return()
  endif()
  set(target rigsense_${module})
  if(module STREQUAL "base")
    return()
  endif()
  add_library(${target} STATIC ${sources})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${module})
  target_link_libraries(${target} PUBLIC rigsense_base)
  foreach(dependency IN LISTS RIGSENSE_MODULE_DEPENDS_${module})
    if(TARGET rigsense_${dependency})
      target_link_libraries(${target} PUBLIC rigsense_${dependency})
    endif()
  endforeach()
  target_link_libraries(${target} PRIVATE nlohmann_json::nlohmann_json Threads::Threads
                                           ${RIGSENSE_MODULE_LIBS_${module}})
  target_include_directories(${target} PRIVATE ${RIGSENSE_MODULE_INCLUDES_${module}})
  target_compile_definitions(${target} PRIVATE ${RIGSENSE_CORE_DEFINITIONS})
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  rigsense_unity(${target})
  set_property(GLOBAL APPEND PROPERTY RIGSENSE_MODULE_LIBRARIES ${target})
endfunction()

# Links `target` with the library of `module` when it has one (else the base).
function(rigsense_link_module target module)
  if(TARGET rigsense_${module})
    target_link_libraries(${target} PRIVATE rigsense_${module})
  else()
    target_link_libraries(${target} PRIVATE rigsense_base)
  endif()
endfunction()

# base: core + geometry
file(GLOB RIGSENSE_BASE_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/src/core/*.cpp" "${PROJECT_SOURCE_DIR}/src/geometry/*.cpp")
# The PnP solvers' float and double instances are compiled once, in src/geometry/pose_solvers_*.cpp;
# whatever links the base sees the headers' extern declarations instead of instantiating them.
# OFF leaves those two files out (every user then instantiates what it uses): scripts/test's
# ThreadSanitizer stage, whose one test uses no solver and spent most of its build on them.
option(RIGSENSE_PREBUILT_POSE_SOLVERS "Compile the PnP solvers' float and double instances once in the base library" ON)
if(NOT RIGSENSE_PREBUILT_POSE_SOLVERS)
  list(REMOVE_ITEM RIGSENSE_BASE_SOURCES "${PROJECT_SOURCE_DIR}/src/geometry/pose_solvers_double.cpp"
       "${PROJECT_SOURCE_DIR}/src/geometry/pose_solvers_float.cpp")
endif()
add_library(rigsense_base STATIC ${RIGSENSE_BASE_SOURCES})
set_target_properties(rigsense_base PROPERTIES EXPORT_NAME base)
target_link_libraries(rigsense_base PUBLIC rigsense Threads::Threads PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(rigsense_base PRIVATE RIGSENSE_VERSION_STRING="${PROJECT_VERSION}")
# Where the models are looked for (src/core/model_files.cpp): the install tree's data folder, as
# cmake/RigsenseInstall.cmake installs models/ there, and this source tree's models/.
include(GNUInstallDirs)
# From an installed program's folder to the models (../share/rigsense/models): an install tree
# moved elsewhere (a copied prefix, a DESTDIR staging) still finds its own models.
file(RELATIVE_PATH rigsense_models_from_bindir "${CMAKE_INSTALL_FULL_BINDIR}"
     "${CMAKE_INSTALL_FULL_DATADIR}/rigsense/models")
set_property(SOURCE "${PROJECT_SOURCE_DIR}/src/core/model_files.cpp" APPEND PROPERTY COMPILE_DEFINITIONS
             RIGSENSE_INSTALLED_MODEL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/rigsense/models"
             RIGSENSE_MODEL_DIR_FROM_EXECUTABLE="${rigsense_models_from_bindir}"
             RIGSENSE_SOURCE_MODEL_DIR="${PROJECT_SOURCE_DIR}/models")
if(RIGSENSE_PREBUILT_POSE_SOLVERS)
  target_compile_definitions(rigsense_base PUBLIC RIGSENSE_PREBUILT_POSE_SOLVERS)
endif()
target_compile_options(rigsense_base PRIVATE -Wall -Wextra)
rigsense_unity(rigsense_base)
# Compiled alone in a unity build: the solver instances (the two slowest files of the tree, a
# batch of their own each) and the pocketsphinx wrapper (sphinxbase's int64 is not OpenCV's).
set_source_files_properties("${PROJECT_SOURCE_DIR}/src/geometry/pose_solvers_double.cpp"
  "${PROJECT_SOURCE_DIR}/src/geometry/pose_solvers_float.cpp"
  "${PROJECT_SOURCE_DIR}/src/audio/keyword_recognizer.cpp" PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
set_property(GLOBAL APPEND PROPERTY RIGSENSE_MODULE_LIBRARIES rigsense_base)

# The other modules, dependencies first.
file(GLOB RIGSENSE_SRC_DIRS LIST_DIRECTORIES true "${PROJECT_SOURCE_DIR}/src/*")
set(RIGSENSE_MODULES "")
foreach(dir IN LISTS RIGSENSE_SRC_DIRS)
  get_filename_component(module "${dir}" NAME)
  if(IS_DIRECTORY "${dir}" AND NOT module MATCHES "^(apps|core|geometry)$")
    list(APPEND RIGSENSE_MODULES ${module})
  endif()
endforeach()
list(REMOVE_ITEM RIGSENSE_MODULES world rig)
foreach(module IN LISTS RIGSENSE_MODULES ITEMS world rig)
  if(IS_DIRECTORY "${PROJECT_SOURCE_DIR}/src/${module}")
    rigsense_add_module_library(${module})
  endif()
endforeach()

# rigsense::all, the umbrella; rigsense::core is its earlier name (include/rigsense/core/ is the
# errors and model lookup, not the umbrella), kept so that existing projects still configure.
add_library(rigsense_all INTERFACE)
add_library(rigsense::all ALIAS rigsense_all)
add_library(rigsense::core ALIAS rigsense_all)
set_target_properties(rigsense_all PROPERTIES EXPORT_NAME all)
get_property(RIGSENSE_MODULE_LIBRARIES GLOBAL PROPERTY RIGSENSE_MODULE_LIBRARIES)
target_link_libraries(rigsense_all INTERFACE ${RIGSENSE_MODULE_LIBRARIES})
