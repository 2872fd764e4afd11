# collider.cpp is the generator's only CGAL translation unit (slow to compile).
target_sources(spatialrel PRIVATE catalog.cpp collider.cpp placement.cpp generate.cpp)
