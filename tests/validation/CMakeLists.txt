porosph_test(test_hydrostatic test_hydrostatic.cpp LABEL physics)
porosph_test(test_poiseuille test_poiseuille.cpp LABEL physics)
porosph_test(test_taylor_green test_taylor_green.cpp LABEL physics)
porosph_test(test_dambreak test_dambreak.cpp LABEL physics)
