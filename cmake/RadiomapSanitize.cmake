# CMAKE_BUILD_TYPE=Sanitize: the whole of radiomap under AddressSanitizer + UndefinedBehaviorSanitizer (issue 15;
# `make test-sanitize` runs the test suite in such a build, build-sanitize/). Any UB report aborts the process
# (-fno-sanitize-recover), so a test that triggers one fails. With RADIOMAP_FUZZ (Clang only) every library also gets
# libFuzzer's coverage instrumentation (-fsanitize=fuzzer-no-link).
set(RADIOMAP_SANITIZE_FLAGS "-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined")
if(RADIOMAP_FUZZ)
  string(APPEND RADIOMAP_SANITIZE_FLAGS " -fsanitize=fuzzer-no-link")
endif()
set(CMAKE_C_FLAGS_SANITIZE "${RADIOMAP_SANITIZE_FLAGS}" CACHE STRING "C flags of the Sanitize build type" FORCE)
set(CMAKE_CXX_FLAGS_SANITIZE "${RADIOMAP_SANITIZE_FLAGS}" CACHE STRING "C++ flags of the Sanitize build type" FORCE)
set(CMAKE_EXE_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined" CACHE STRING "Sanitize linker flags" FORCE)
set(CMAKE_SHARED_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined" CACHE STRING "Sanitize linker flags" FORCE)
mark_as_advanced(CMAKE_C_FLAGS_SANITIZE CMAKE_CXX_FLAGS_SANITIZE CMAKE_EXE_LINKER_FLAGS_SANITIZE
                 CMAKE_SHARED_LINKER_FLAGS_SANITIZE)
