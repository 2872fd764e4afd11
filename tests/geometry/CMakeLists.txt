spatialrel_add_test(io_test io_test.cpp)
# io_test also runs the spatialrel_scene tool on bad input.
if(TARGET spatialrel_scene)
  add_dependencies(io_test spatialrel_scene)
  target_compile_definitions(io_test PRIVATE
    SPATIALREL_SCENE_APP="$<TARGET_FILE:spatialrel_scene>")
endif()

spatialrel_add_test(transform_test transform_test.cpp)
target_link_libraries(transform_test PRIVATE Ceres::ceres)
