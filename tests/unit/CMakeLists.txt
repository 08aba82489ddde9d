porosph_test(test_kernels test_kernels.cpp)
porosph_test(test_neighbors test_neighbors.cpp)
porosph_test(test_particles test_particles.cpp)
porosph_test(test_geometry test_geometry.cpp)
porosph_test(test_ppe test_ppe.cpp NO_LEAK_CHECK)
porosph_test(test_amg_cycle test_amg_cycle.cpp)
porosph_test(test_case_loader test_case_loader.cpp)
porosph_test(test_output test_output.cpp)
# Reads the VTK files that test_output wrote back with VTK's own XML readers (python3-vtk9).
add_test(NAME vtk_readback
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/check_vtk_readback.py
                 $<TARGET_FILE:porosph> ${CMAKE_CURRENT_BINARY_DIR}/vtk_readback)
set_tests_properties(vtk_readback PROPERTIES LABELS unit ENVIRONMENT "${POROSPH_BINARY_TEST_ENV}")
porosph_test(test_checkpoint test_checkpoint.cpp NO_LEAK_CHECK)
porosph_test(test_reliability test_reliability.cpp NO_LEAK_CHECK)
# Exit codes, messages, diagnostic files and SIGINT + resume through the command line.
add_test(NAME cli_reliability
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_cli_reliability.py
                 $<TARGET_FILE:porosph> ${CMAKE_CURRENT_BINARY_DIR}/cli_reliability)
set_tests_properties(cli_reliability PROPERTIES LABELS unit ENVIRONMENT "${POROSPH_BINARY_TEST_ENV}")
porosph_test(test_probes test_probes.cpp)
porosph_test(test_turbulence test_turbulence.cpp)
porosph_test(test_grid_output test_grid_output.cpp)
porosph_test(test_packing test_packing.cpp NO_LEAK_CHECK)
porosph_test(test_porosity_reference test_porosity_reference.cpp)
porosph_test(test_step_stages test_step_stages.cpp NO_LEAK_CHECK)
porosph_test(test_free_surface test_free_surface.cpp)
