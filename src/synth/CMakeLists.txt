# collider.cpp is the generator's only CGAL translation unit (slow to
# compile). It is built apart because CGAL requires -frounding-math, which
# must not reach the rest of the library: it blocks floating-point
# optimisations in the projection and network kernels.
target_sources(spatialrel PRIVATE catalog.cpp placement.cpp object_clouds.cpp generate.cpp arranger.cpp continuous_relation.cpp
                            user_objects.cpp resting.cpp shape_families.cpp shape_family_clouds.cpp
                            views.cpp)
add_library(spatialrel_cgal OBJECT collider.cpp)
set_target_properties(spatialrel_cgal PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_features(spatialrel_cgal PRIVATE cxx_std_17)
target_include_directories(spatialrel_cgal PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(spatialrel_cgal PRIVATE CGAL::CGAL Eigen3::Eigen spatialrel_build_flags)
target_sources(spatialrel PRIVATE $<TARGET_OBJECTS:spatialrel_cgal>)
# CGAL's libraries without its compile options.
get_target_property(_cgal_libs CGAL::CGAL INTERFACE_LINK_LIBRARIES)
target_link_libraries(spatialrel PRIVATE ${_cgal_libs})
