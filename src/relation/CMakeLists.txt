target_sources(spatialrel PRIVATE oracle.cpp plausibility.cpp analysis.cpp cloud_model.cpp kdtree.cpp
                                  relative_pose.cpp roles.cpp)
# hull2d.cpp is the oracle's only CGAL translation unit. Like the generator's
# (src/synth/CMakeLists.txt) it is built apart so that CGAL's -frounding-math
# stays in it; CGAL's libraries are linked by src/synth.
add_library(spatialrel_relation_cgal OBJECT hull2d.cpp)
set_target_properties(spatialrel_relation_cgal PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_features(spatialrel_relation_cgal PRIVATE cxx_std_17)
target_include_directories(spatialrel_relation_cgal PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(spatialrel_relation_cgal PRIVATE CGAL::CGAL Eigen3::Eigen spatialrel_build_flags)
target_sources(spatialrel PRIVATE $<TARGET_OBJECTS:spatialrel_relation_cgal>)
