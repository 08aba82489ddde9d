# porosph_bench: Google Benchmark timings of the solver phases (issue 5). `make bench` builds and
# runs it and writes bench/results.csv; docs/performance.md shows the figures.
find_package(benchmark REQUIRED)

add_executable(porosph_bench bench_solver.cpp)
target_link_libraries(porosph_bench PRIVATE porosph_app benchmark::benchmark OpenMP::OpenMP_CXX
                                            porosph_warnings)
# The end-to-end dam-break benchmark reads the shipped case.
target_compile_definitions(porosph_bench PRIVATE POROSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
