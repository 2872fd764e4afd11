target_sources(spatialrel PRIVATE figure.cpp)
