target_sources(spatialrel PRIVATE dataset.cpp views.cpp)
