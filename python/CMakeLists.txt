# One extension module per python/src/<module>.cpp, named rigsense._<module>, so each module
# builds (and fails) on its own. Types registered by one (RigidTransform, ...) are visible to
# the others once imported (pybind11 shares its type registry within a process).
# The build tree gets a complete importable package in ${RIGSENSE_PYTHON_BUILD_DIR}/rigsense (the
# pure-Python files copied beside the extensions); setup.py sets RIGSENSE_PYTHON_OUTPUT_DIR.
set(PYTHON_EXECUTABLE "${RIGSENSE_PYTHON}" CACHE FILEPATH "" FORCE)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(RIGSENSE_PYTHON_OUTPUT_DIR "" CACHE PATH "Where the extensions go (default: the build tree's package)")
if(RIGSENSE_PYTHON_OUTPUT_DIR)
  set(package_dir "${RIGSENSE_PYTHON_OUTPUT_DIR}")
else()
  set(package_dir "${RIGSENSE_PYTHON_BUILD_DIR}/rigsense")
  file(GLOB_RECURSE RIGSENSE_PY_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/rigsense/*")
  add_custom_target(rigsense_python_package ALL
    COMMAND ${CMAKE_COMMAND} -E copy_directory "${CMAKE_CURRENT_SOURCE_DIR}/rigsense" "${package_dir}"
    DEPENDS ${RIGSENSE_PY_SOURCES}
    COMMENT "Copying the rigsense Python package into the build tree")
endif()

add_custom_target(rigsense_python)

# The committed models go inside the package (rigsense/models/<kind>/), where
# LandmarkDetector.default() and PupilRefiner.default() look first, so a pip-installed rigsense
# has them too.
set(packaged_models "")
foreach(model IN ITEMS landmarks/sdm_fgnet.rsm landmarks/sdm_fgnet_turned.rsm pupil/pupil_refiner_fgnet.rsm)
  if(EXISTS "${PROJECT_SOURCE_DIR}/models/${model}")
    add_custom_command(OUTPUT "${package_dir}/models/${model}"
      COMMAND ${CMAKE_COMMAND} -E copy_if_different "${PROJECT_SOURCE_DIR}/models/${model}" "${package_dir}/models/${model}"
      DEPENDS "${PROJECT_SOURCE_DIR}/models/${model}"
      COMMENT "Copying models/${model} into the Python package")
    list(APPEND packaged_models "${package_dir}/models/${model}")
  endif()
endforeach()
if(packaged_models)
  add_custom_target(rigsense_python_models ALL DEPENDS ${packaged_models})
  if(TARGET rigsense_python_package)
    add_dependencies(rigsense_python_models rigsense_python_package)
  endif()
  add_dependencies(rigsense_python rigsense_python_models)
endif()
file(GLOB RIGSENSE_BINDING_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
foreach(binding_source IN LISTS RIGSENSE_BINDING_SOURCES)
  get_filename_component(module "${binding_source}" NAME_WE)
  # NO_EXTRAS: no link-time optimisation (it serialises the link and costs minutes on 2 cores)
  pybind11_add_module(_${module} NO_EXTRAS "${binding_source}")
  # An extension is named <module> or <module>_<part> (face_eyes, geometry_pose) and links that
  # module's library.
  string(REGEX MATCH "^[a-z]+" library_module "${module}")
  rigsense_link_module(_${module} ${library_module})
  target_include_directories(_${module} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
  target_compile_options(_${module} PRIVATE -Wall -Wextra)
  target_compile_definitions(_${module} PRIVATE RIGSENSE_PY_MODULE=_${module})
  set_target_properties(_${module} PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${package_dir}")
  if(TARGET rigsense_python_package)
    add_dependencies(_${module} rigsense_python_package)
  endif()
  add_dependencies(rigsense_python _${module})
endforeach()
