# Module libraries, in dependency order. A module may only use the ones listed in its DEPS.
porosph_module(core SOURCES core/log.cpp DEPS fmt::fmt)
porosph_module(particles SOURCES particles/particle_store.cpp DEPS porosph_core)
porosph_module(kernels SOURCES kernels/kernel.cpp DEPS porosph_core)
porosph_module(neighbors SOURCES neighbors/cell_list.cpp DEPS porosph_particles OpenMP::OpenMP_CXX)
porosph_module(operators SOURCES operators/sph_operators.cpp operators/pair_list.cpp
               DEPS porosph_neighbors porosph_kernels)
porosph_module(physics SOURCES physics/viscosity.cpp physics/shifting.cpp physics/porous.cpp
                       physics/damping_zone.cpp physics/packing.cpp physics/porosity_reference.cpp
               DEPS porosph_operators)
porosph_module(boundary SOURCES boundary/free_surface.cpp boundary/walls.cpp
               DEPS porosph_operators)
porosph_module(solver SOURCES solver/ppe.cpp solver/parallel_cg.cpp solver/hypre_amg.cpp solver/amg_cycle.cpp solver/time_step.cpp solver/pressure_projection.cpp solver/step_neighbors.cpp solver/stages.cpp solver/projection.cpp
               DEPS porosph_physics porosph_boundary Eigen3::Eigen)
# hypre (Debian's libhypre-dev, MPI-based; no pkg-config file): only solver/hypre_amg.cpp sees it.
set(MPI_CXX_SKIP_MPICXX ON)  # the C API only (no deprecated C++ bindings)
find_package(MPI REQUIRED COMPONENTS CXX)
find_path(HYPRE_INCLUDE_DIR HYPRE.h PATH_SUFFIXES hypre REQUIRED)
find_library(HYPRE_LIBRARY HYPRE REQUIRED)
target_include_directories(porosph_solver SYSTEM PRIVATE ${HYPRE_INCLUDE_DIR})
target_link_libraries(porosph_solver PRIVATE ${HYPRE_LIBRARY} MPI::MPI_CXX)
porosph_module(io SOURCES io/case_loader.cpp io/case_keys.cpp io/vtk_writer.cpp io/vti_writer.cpp io/csv_writer.cpp
                          io/atomic_file.cpp io/checkpoint.cpp
               DEPS porosph_particles yaml-cpp)
porosph_module(app SOURCES app/geometry.cpp app/footprint.cpp app/simulation.cpp app/runner.cpp app/probes.cpp app/grid_output.cpp
               DEPS porosph_solver porosph_io)
