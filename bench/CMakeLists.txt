# porosph_bench: Google Benchmark timings of the solver phases (issue 5). `make bench` builds and
# runs it and writes bench/results.csv; docs/performance.md shows the figures.
find_package(benchmark REQUIRED)

add_executable(porosph_bench bench_solver.cpp)
target_link_libraries(porosph_bench PRIVATE porosph_app benchmark::benchmark OpenMP::OpenMP_CXX
                                            porosph_warnings)
