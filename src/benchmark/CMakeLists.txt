target_sources(spatialrel PRIVATE test_objects.cpp fresh_objects.cpp combinations.cpp judging.cpp runs.cpp tables.cpp views.cpp)
