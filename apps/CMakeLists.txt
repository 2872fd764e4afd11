# Command-line tools: thin main()s over the library (parse flags, call, print, exit).
# Flags are parsed with CLI11 (header-only); cli.hpp holds the conventions.
find_package(CLI11 2.1 CONFIG REQUIRED)
add_library(spatialrel_cli STATIC cli.cpp)
target_link_libraries(spatialrel_cli PUBLIC spatialrel CLI11::CLI11 PRIVATE spatialrel_build_flags)

function(spatialrel_add_app name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE spatialrel spatialrel_cli spatialrel_build_flags)
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

spatialrel_add_app(spatialrel_scene)
spatialrel_add_app(spatialrel_project)
spatialrel_add_app(spatialrel_synth)
spatialrel_add_app(spatialrel_relation)
spatialrel_add_app(spatialrel_train)
target_link_libraries(spatialrel_train PRIVATE OpenMP::OpenMP_CXX)
spatialrel_add_app(spatialrel_eval)

# The imitation benchmark (a separate command, not a test). It defaults to
# the bundled model of this source tree.
spatialrel_add_app(spatialrel_bench_imitation)
target_compile_definitions(spatialrel_bench_imitation PRIVATE
  SPATIALREL_DEFAULT_MODEL="${PROJECT_SOURCE_DIR}/data/models/default.srm")
