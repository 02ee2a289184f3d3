# ctest script: install the build tree to a scratch prefix and build + run examples/consumer
# against it with find_package(rigsense), as a user's project would.
set(prefix "${BUILD_DIR}/consumer-test/prefix")
set(consumer_build "${BUILD_DIR}/consumer-test/build")
file(REMOVE_RECURSE "${BUILD_DIR}/consumer-test")
execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}" RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "cmake --install failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S "${SOURCE_DIR}/examples/consumer" -B "${consumer_build}"
                        -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring examples/consumer against ${prefix} failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build "${consumer_build}" -j2 RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building examples/consumer failed (${rc})")
endif()
# The installed models: the consumer finds them under the prefix's data folder. The library looks in
# the data folder of the prefix it was configured with; installed elsewhere, RIGSENSE_MODEL_DIR
# points at them (docs/DEVELOPING.md).
include(GNUInstallDirs)
set(models "${prefix}/${CMAKE_INSTALL_DATADIR}/rigsense/models")
execute_process(COMMAND ${CMAKE_COMMAND} -E env RIGSENSE_MODEL_DIR=${models} "${consumer_build}/rigsense_consumer"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "${out}")
if(rc)
  message(FATAL_ERROR "rigsense_consumer exited with ${rc}")
endif()
if(NOT out MATCHES "landmark model: ${models}/landmarks/sdm_fgnet.rsm")
  message(FATAL_ERROR "the installed landmark model was not found under ${models}")
endif()
# A program installed in a prefix finds that prefix's models without RIGSENSE_MODEL_DIR, wherever
# the prefix was moved: the consumer placed in <moved prefix>/bin looks in ../share/rigsense/models
# (the configured prefix has no models here, and the source tree comes after).
set(moved "${BUILD_DIR}/consumer-test/moved-prefix")
file(COPY "${prefix}/" DESTINATION "${moved}")
file(COPY "${consumer_build}/rigsense_consumer" DESTINATION "${moved}/${CMAKE_INSTALL_BINDIR}")
set(moved_models "${moved}/${CMAKE_INSTALL_DATADIR}/rigsense/models")
if(EXISTS "${CONFIGURED_MODEL_DIR}")
  message(STATUS "skipping the moved-prefix check: ${CONFIGURED_MODEL_DIR} (the configured prefix's) exists")
else()
  execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=RIGSENSE_MODEL_DIR --unset=RIGSENSE_LANDMARK_MODEL
                          "${moved}/${CMAKE_INSTALL_BINDIR}/rigsense_consumer"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out)
  message(STATUS "${out}")
  if(rc OR NOT out MATCHES "landmark model: ${moved_models}/landmarks/sdm_fgnet.rsm")
    message(FATAL_ERROR "a program in the moved prefix did not find the prefix's own models (${rc})")
  endif()
endif()
