target_sources(spatialrel PRIVATE error.cpp atomic_file.cpp self_match.cpp)
