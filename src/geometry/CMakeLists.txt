target_sources(spatialrel PRIVATE scene.cpp)
