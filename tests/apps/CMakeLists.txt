# Tests that run the built tools as a user would.
spatialrel_add_test(project_tool_test project_tool_test.cpp)
add_dependencies(project_tool_test spatialrel_project)
target_link_libraries(project_tool_test PRIVATE ${OpenCV_LIBS})
target_include_directories(project_tool_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(project_tool_test PRIVATE
  SPATIALREL_PROJECT_APP="$<TARGET_FILE:spatialrel_project>")

spatialrel_add_test(train_tool_test train_tool_test.cpp)
add_dependencies(train_tool_test spatialrel_train spatialrel_eval spatialrel_synth)
target_compile_definitions(train_tool_test PRIVATE
  SPATIALREL_TRAIN_APP="$<TARGET_FILE:spatialrel_train>"
  SPATIALREL_EVAL_APP="$<TARGET_FILE:spatialrel_eval>"
  SPATIALREL_SYNTH_APP="$<TARGET_FILE:spatialrel_synth>")

spatialrel_add_test(relation_tool_test relation_tool_test.cpp)
add_dependencies(relation_tool_test spatialrel_relation)
target_compile_definitions(relation_tool_test PRIVATE
  SPATIALREL_RELATION_APP="$<TARGET_FILE:spatialrel_relation>")

# cli.hpp in-process: flag conventions and exit codes.
spatialrel_add_test(cli_test cli_test.cpp)
target_link_libraries(cli_test PRIVATE spatialrel_cli)
target_include_directories(cli_test PRIVATE ${PROJECT_SOURCE_DIR}/apps)

spatialrel_add_test(imitate_tool_test imitate_tool_test.cpp)
add_dependencies(imitate_tool_test spatialrel_imitate)
target_link_libraries(imitate_tool_test PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(imitate_tool_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(imitate_tool_test PRIVATE
  SPATIALREL_IMITATE_APP="$<TARGET_FILE:spatialrel_imitate>")

# spatialrel_train under mpirun (tools built with MPI only).
if(SPATIALREL_MPI)
  spatialrel_add_test(train_mpi_test train_mpi_test.cpp)
  add_dependencies(train_mpi_test spatialrel_train spatialrel_synth)
  target_compile_definitions(train_mpi_test PRIVATE
    SPATIALREL_TRAIN_APP="$<TARGET_FILE:spatialrel_train>"
    SPATIALREL_SYNTH_APP="$<TARGET_FILE:spatialrel_synth>"
    SPATIALREL_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

# scripts/cross_validate.sh on a tiny dataset.
spatialrel_add_test(cross_validate_test cross_validate_test.cpp)
add_dependencies(cross_validate_test spatialrel_train spatialrel_eval spatialrel_synth)
if(SPATIALREL_MPI)
  target_compile_definitions(cross_validate_test PRIVATE SPATIALREL_TEST_MPI)
endif()

# spatialrel_bench_imitation's --only and --scenes.
spatialrel_add_test(bench_imitation_tool_test bench_imitation_tool_test.cpp)
add_dependencies(bench_imitation_tool_test spatialrel_bench_imitation spatialrel_synth)
target_compile_definitions(bench_imitation_tool_test PRIVATE
  SPATIALREL_BENCH_IMITATION_APP="$<TARGET_FILE:spatialrel_bench_imitation>"
  SPATIALREL_SYNTH_APP="$<TARGET_FILE:spatialrel_synth>")

spatialrel_add_test(synth_tool_test synth_tool_test.cpp)
add_dependencies(synth_tool_test spatialrel_synth)
target_compile_definitions(synth_tool_test PRIVATE
  SPATIALREL_SYNTH_APP="$<TARGET_FILE:spatialrel_synth>")

spatialrel_add_test(views_tool_test views_tool_test.cpp)
add_dependencies(views_tool_test spatialrel_train spatialrel_eval spatialrel_synth)
target_compile_definitions(views_tool_test PRIVATE
  SPATIALREL_TRAIN_APP="$<TARGET_FILE:spatialrel_train>"
  SPATIALREL_EVAL_APP="$<TARGET_FILE:spatialrel_eval>"
  SPATIALREL_SYNTH_APP="$<TARGET_FILE:spatialrel_synth>")
