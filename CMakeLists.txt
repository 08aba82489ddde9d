cmake_minimum_required(VERSION 3.25)
project(porosph VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(POROSPH_WERROR "Treat warnings as errors" ON)
option(POROSPH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(POROSPH_BUILD_TESTS "Build the tests" ON)
option(POROSPH_BUILD_BENCH "Build the benchmarks" OFF)
option(POROSPH_BUILD_FUZZ "Build the libFuzzer targets (clang; make fuzz)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(OpenMP REQUIRED)

add_library(porosph_warnings INTERFACE)
target_compile_options(porosph_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
if(POROSPH_WERROR)
  target_compile_options(porosph_warnings INTERFACE -Werror)
endif()
if(POROSPH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(POROSPH_BUILD_FUZZ)
  # Coverage instrumentation and ASan + UBSan for every library; the fuzz executables add the
  # libFuzzer driver at link time (tests/fuzz).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

configure_file(src/porosph/core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/porosph/core/version.hpp)

# porosph_module(NAME SOURCES ... DEPS ...): one folder under src/porosph is one library target.
function(porosph_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS" ${ARGN})
  add_library(porosph_${name} STATIC ${M_SOURCES})
  target_include_directories(porosph_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src
                                                    ${CMAKE_BINARY_DIR}/generated)
  target_link_libraries(porosph_${name} PUBLIC ${M_DEPS} PRIVATE porosph_warnings)
endfunction()

add_subdirectory(src/porosph)
add_subdirectory(apps/porosph)

if(POROSPH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(POROSPH_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(POROSPH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
