# radiomap_set_warnings(<target>): the one place that sets compiler warnings, per target.
function(radiomap_set_warnings target)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local> -Wnon-virtual-dtor -Wno-deprecated-copy>)
  # (-Wshadow=local is GCC's spelling; the fuzz build is Clang)
  if(RADIOMAP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
option(RADIOMAP_WERROR "Treat warnings as errors (CI)" OFF)
