find_package(GTest REQUIRED)
include(GoogleTest)

# Test data from ../shared/validation (beside the clone; never copied into the repository).
get_filename_component(POROSPH_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)
set(POROSPH_SHARED_DIR "${POROSPH_SHARED_DIR}" CACHE PATH "The shared/ folder with validation data")

# porosph_test(NAME FILE... [LABEL l]): one GoogleTest executable registered with ctest.
# NO_LEAK_CHECK: under POROSPH_SANITIZE, LeakSanitizer is off for this executable. Used for the
# tests that start MPI for hypre: Open MPI's process-lifetime allocations come from components
# it dlcloses at MPI_Finalize, so their stacks end in "<unknown module>" and no suppression
# (solver/hypre_amg.cpp) can name them. AddressSanitizer and UBSan still check those tests.
function(porosph_test name)
  cmake_parse_arguments(T "NO_LEAK_CHECK" "LABEL" "" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE porosph_app GTest::gtest_main porosph_warnings)
  target_compile_definitions(${name} PRIVATE
    POROSPH_SHARED_DIR="${POROSPH_SHARED_DIR}"
    POROSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    POROSPH_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT T_LABEL)
    set(T_LABEL unit)
  endif()
  # ctest runs tests side by side (-j): one OpenMP thread each keeps the cores from being
  # oversubscribed (spinning OpenMP barriers then cost far more than they save).
  set(T_LEAKS "")
  if(POROSPH_SANITIZE AND T_NO_LEAK_CHECK)
    set(T_LEAKS ENVIRONMENT_MODIFICATION ASAN_OPTIONS=set:detect_leaks=0)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${T_LABEL} ENVIRONMENT OMP_NUM_THREADS=1
                       ${T_LEAKS} DISCOVERY_TIMEOUT 60)
endfunction()

# The environment of a ctest that runs the porosph binary, which starts MPI for hypre whenever a
# case takes the production scheme's default solver (amg_pcg): LeakSanitizer off under
# POROSPH_SANITIZE, as for NO_LEAK_CHECK above.
set(POROSPH_BINARY_TEST_ENV OMP_NUM_THREADS=1)
if(POROSPH_SANITIZE)
  list(APPEND POROSPH_BINARY_TEST_ENV ASAN_OPTIONS=detect_leaks=0)
endif()

add_subdirectory(unit)
add_subdirectory(validation)
add_test(NAME post_tools COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_post_tools.py)
set_tests_properties(post_tools PROPERTIES LABELS unit)
# Free surface of the porous dam-break validation (tools/porosph_post/porous_dambreak.py).
add_test(NAME post_porous_dambreak
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_porous_dambreak_post.py)
set_tests_properties(post_porous_dambreak PROPERTIES LABELS unit)
# Flume post-processing (tools/porosph_post/flume.py) on a synthetic folder with a known back
# vortex, and end to end on a tiny porosph run with output.grid (.vti read back with VTK).
add_test(NAME post_flume COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_post_flume.py)
add_test(NAME post_flume_run
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_post_flume_run.py
                 $<TARGET_FILE:porosph> ${CMAKE_CURRENT_BINARY_DIR}/post_flume_run)
# The `make paper` driver (tools/paper.py) on two tiny stand-in cases, shortened.
add_test(NAME post_flume_paper
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_post_flume_paper.py
                 $<TARGET_FILE:porosph> ${CMAKE_CURRENT_BINARY_DIR}/post_flume_paper)
# The standing-wave measurements (tools/standing_wave.py) on a synthetic exact linear wave.
add_test(NAME post_standing_wave
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_standing_wave_tool.py)
set_tests_properties(post_standing_wave PROPERTIES LABELS unit)
# Every shipped case passes `porosph check`.
add_test(NAME shipped_cases
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_shipped_cases.py
                 $<TARGET_FILE:porosph> ${PROJECT_SOURCE_DIR}/cases)
# post_flume_run and post_flume_paper run flume cases on the production scheme's AMG (MPI).
set_tests_properties(post_flume post_flume_run post_flume_paper shipped_cases PROPERTIES LABELS unit
                     ENVIRONMENT "${POROSPH_BINARY_TEST_ENV}")
# The fuzz corpus (tests/fuzz/corpus: seeds and every input a fuzz run found failing) replayed
# through the fuzz harness's contract, with GCC (tests/fuzz/replay_main.cpp).
add_executable(fuzz_corpus_replay fuzz/fuzz_case_loader.cpp fuzz/replay_main.cpp)
target_link_libraries(fuzz_corpus_replay PRIVATE porosph_io porosph_warnings)
add_test(NAME fuzz_corpus_replay
         COMMAND $<TARGET_FILE:fuzz_corpus_replay> ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus)
# Hostile and huge input through the binary: the fuzz corpus, absurd spacings, limits, a bow-tie,
# a huge file, deep nesting: exit 2 with a message, never "unexpected error", nothing written.
add_test(NAME hostile_input
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_hostile_input.py
                 $<TARGET_FILE:porosph> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/hostile_input
                 $<$<BOOL:${POROSPH_SANITIZE}>:--sanitized>)
set_tests_properties(fuzz_corpus_replay PROPERTIES LABELS unit ENVIRONMENT OMP_NUM_THREADS=1)
set_tests_properties(hostile_input PROPERTIES LABELS unit
                     ENVIRONMENT "${POROSPH_BINARY_TEST_ENV}")
