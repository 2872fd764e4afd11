spatialrel_add_test(imitation_test imitation_test.cpp)
spatialrel_add_test(imitation_feasibility_test feasibility_cost_test.cpp)
spatialrel_add_test(imitation_contact_test contact_test.cpp)
spatialrel_add_test(imitation_candidates_test candidates_test.cpp)
spatialrel_add_test(imitation_stages_test stages_test.cpp)
target_link_libraries(imitation_stages_test PRIVATE OpenMP::OpenMP_CXX)  # waves of one result per thread
# poses.json through the library; the test edits documents with nlohmann-json.
spatialrel_add_test(imitation_io_test imitation_io_test.cpp)
target_link_libraries(imitation_io_test PRIVATE nlohmann_json::nlohmann_json)
spatialrel_add_test(imitation_supports_test supports_test.cpp)
spatialrel_add_test(imitation_matrix_test matrix_test.cpp)
# The one table of the imitator's settings; the test reads its JSON with nlohmann-json.
spatialrel_add_test(imitation_options_test options_test.cpp)
target_link_libraries(imitation_options_test PRIVATE nlohmann_json::nlohmann_json)
spatialrel_add_test(imitation_pipeline_test pipeline_test.cpp)
target_link_libraries(imitation_pipeline_test PRIVATE OpenMP::OpenMP_CXX)  # the context sets the team size
spatialrel_add_test(imitation_overhang_test overhang_test.cpp)
