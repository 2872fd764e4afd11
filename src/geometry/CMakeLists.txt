target_sources(spatialrel PRIVATE scene.cpp)
target_sources(spatialrel PRIVATE pcd_io.cpp mesh_io.cpp)
