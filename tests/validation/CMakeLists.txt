porosph_test(test_hydrostatic test_hydrostatic.cpp LABEL physics)
