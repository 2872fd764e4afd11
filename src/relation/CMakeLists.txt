target_sources(spatialrel PRIVATE oracle.cpp kdtree.cpp hull2d.cpp)
