# The libFuzzer target (make fuzz): configured only with POROSPH_BUILD_FUZZ=ON and clang.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "POROSPH_BUILD_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()
add_executable(fuzz_case_loader fuzz_case_loader.cpp)
target_link_libraries(fuzz_case_loader PRIVATE porosph_io porosph_warnings)
target_link_options(fuzz_case_loader PRIVATE -fsanitize=fuzzer)
