# The depth camera and the tabletop segmentation. The segmentation uses PCL's
# filters, sample consensus, clustering and LCCP / supervoxels, components
# the rest of the library does not need; they are linked privately.
find_package(PCL 1.13 REQUIRED COMPONENTS common io filters features kdtree octree search
             sample_consensus segmentation)
target_sources(spatialrel PRIVATE camera.cpp completion.cpp segment.cpp scan_io.cpp)
target_link_libraries(spatialrel PRIVATE ${PCL_LIBRARIES})
