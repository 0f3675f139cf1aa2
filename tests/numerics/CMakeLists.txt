# numerics tests: the 2D similarity fit and the One Euro filter.
avateer_test(numerics LABELS unit SOURCES similarity_2d_test.cpp one_euro_test.cpp LIBS avateer::numerics)
