# Command-line tools: one executable per src/apps/<tool>/main.cpp, named rigsense-<tool>.
file(GLOB RIGSENSE_APP_DIRS LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(app_dir IN LISTS RIGSENSE_APP_DIRS)
  if(IS_DIRECTORY "${app_dir}" AND EXISTS "${app_dir}/main.cpp")
    get_filename_component(tool "${app_dir}" NAME)
    file(GLOB app_sources CONFIGURE_DEPENDS "${app_dir}/*.cpp")
    add_executable(rigsense-${tool} ${app_sources})
    target_link_libraries(rigsense-${tool} PRIVATE rigsense::all)
    target_link_libraries(rigsense-${tool} PRIVATE nlohmann_json::nlohmann_json)
    target_compile_options(rigsense-${tool} PRIVATE -Wall -Wextra)
    # The data folder goes only to a main.cpp that uses it: an absolute path in a -D makes that
    # compile miss ccache in a clone at another path.
    file(READ "${app_dir}/main.cpp" main_text)
    if(main_text MATCHES "RIGSENSE_DEFAULT_DATA_DIR")
      set_property(SOURCE "${app_dir}/main.cpp" APPEND PROPERTY COMPILE_DEFINITIONS
                   RIGSENSE_DEFAULT_DATA_DIR="${RIGSENSE_DATA_DIR}")
    endif()
    install(TARGETS rigsense-${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
