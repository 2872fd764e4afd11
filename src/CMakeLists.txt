# One library; each stage of the data flow adds its sources from its own folder.
add_library(spatialrel)
add_library(spatialrel::spatialrel ALIAS spatialrel)
set_target_properties(spatialrel PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  EXPORT_NAME spatialrel)
target_compile_features(spatialrel PUBLIC cxx_std_17)
target_include_directories(spatialrel
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(spatialrel PRIVATE SPATIALREL_BUILDING_LIBRARY)
target_link_libraries(spatialrel
  PUBLIC Eigen3::Eigen
  PRIVATE $<BUILD_INTERFACE:spatialrel_build_flags> OpenMP::OpenMP_CXX
          ${PCL_LIBRARIES} ${OpenCV_LIBS} assimp::assimp Ceres::ceres)
target_include_directories(spatialrel SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})

add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(projection)
add_subdirectory(nn)
add_subdirectory(vis)
add_subdirectory(data)
add_subdirectory(synth)
add_subdirectory(relation)
add_subdirectory(metric)
add_subdirectory(imitation)
add_subdirectory(physics)
add_subdirectory(perception)
add_subdirectory(benchmark)
