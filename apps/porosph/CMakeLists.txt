add_executable(porosph main.cpp)
target_link_libraries(porosph PRIVATE porosph_app porosph_warnings CLI11::CLI11)
set_target_properties(porosph PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
