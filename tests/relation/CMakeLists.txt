spatialrel_add_test(oracle_test density_test.cpp solid_test.cpp plausibility_test.cpp)
