target_sources(spatialrel PRIVATE projector.cpp)
