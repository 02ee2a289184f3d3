# RIGSENSE_SANITIZE="address;undefined" (or "thread") instruments every target of the build.
if(RIGSENSE_SANITIZE)
  list(JOIN RIGSENSE_SANITIZE "," _rigsense_sanitizers)
  message(STATUS "rigsense: sanitizers ${_rigsense_sanitizers}")
  add_compile_options(-fsanitize=${_rigsense_sanitizers} -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g1)
  add_link_options(-fsanitize=${_rigsense_sanitizers})
endif()
