# Feasibility (docs/method.md §12). simulation.cpp is the only translation unit that
# includes Bullet; Bullet stays out of the public headers.
target_sources(spatialrel PRIVATE feasibility.cpp simulation.cpp)
target_link_libraries(spatialrel PRIVATE PkgConfig::BULLET)
