spatialrel_add_test(perception_test camera_test.cpp completion_test.cpp segment_test.cpp)
# The segmentation tool as a user runs it, on scans of spatialrel_scene --view.
if(TARGET spatialrel_segment)
  spatialrel_add_test(segment_tool_test segment_tool_test.cpp)
  add_dependencies(segment_tool_test spatialrel_segment spatialrel_scene)
  target_compile_definitions(segment_tool_test PRIVATE
    SPATIALREL_SEGMENT_APP="$<TARGET_FILE:spatialrel_segment>"
    SPATIALREL_SCENE_APP="$<TARGET_FILE:spatialrel_scene>")
endif()
