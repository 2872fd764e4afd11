target_sources(spatialrel PRIVATE error.cpp atomic_file.cpp)
