# Command-line tools: thin main()s over the library (parse flags, call, print, exit).
# Flags are parsed with CLI11 (header-only); cli.hpp holds the conventions.
find_package(CLI11 2.1 CONFIG REQUIRED)
add_library(spatialrel_cli STATIC cli.cpp)
target_link_libraries(spatialrel_cli PUBLIC spatialrel CLI11::CLI11 PRIVATE spatialrel_build_flags)
# cli.cpp and spatialrel_imitate.cpp use one internal helper of the library
# (core/atomic_file.hpp, exported by it), so that the tools write files the
# way the library does.
target_include_directories(spatialrel_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)
# The bundled model, relative to the tools: installed, it is
# <prefix>/share/spatialrel/models/default.srm beside <prefix>/bin (top
# CMakeLists.txt); the build copies it to the same place relative to the
# build's tools. Only this relative path is compiled in, no path of the
# machine that built the tools (cli::bundled_model_path).
include(GNUInstallDirs)
file(RELATIVE_PATH spatialrel_bundled_model ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/spatialrel/models/default.srm)
target_compile_definitions(spatialrel_cli PUBLIC
  SPATIALREL_BUNDLED_MODEL="${spatialrel_bundled_model}")
get_filename_component(spatialrel_build_model
  ${CMAKE_CURRENT_BINARY_DIR}/${spatialrel_bundled_model} ABSOLUTE)
add_custom_command(OUTPUT ${spatialrel_build_model}
  COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/data/models/default.srm
          ${spatialrel_build_model}
  DEPENDS ${PROJECT_SOURCE_DIR}/data/models/default.srm
  COMMENT "Copying the bundled model to where the build's tools look for it")
add_custom_target(spatialrel_bundled_model DEPENDS ${spatialrel_build_model})

# The commit the tools were built from, for the provenance header of the
# benchmark tools (cli::provenance): looked up at every build, so that a
# header never names an older commit than the tools'.
find_package(Git QUIET)
set(spatialrel_git "")
if(GIT_FOUND)
  set(spatialrel_git "${GIT_EXECUTABLE}")
endif()
add_custom_target(spatialrel_commit_id
  COMMAND ${CMAKE_COMMAND} -DGIT=${spatialrel_git} -DSOURCE=${PROJECT_SOURCE_DIR}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/spatialrel_commit.inc -P ${PROJECT_SOURCE_DIR}/cmake/commit_id.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/spatialrel_commit.inc
  COMMENT "" VERBATIM)
add_dependencies(spatialrel_cli spatialrel_commit_id)
target_include_directories(spatialrel_cli PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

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
# Data-parallel training over MPI (top-level option SPATIALREL_MPI): only
# the tool links MPI; the library sees the Communicator interface.
if(SPATIALREL_MPI)
  target_sources(spatialrel_train PRIVATE processes_mpi.cpp)
  target_link_libraries(spatialrel_train PRIVATE MPI::MPI_CXX)
else()
  target_sources(spatialrel_train PRIVATE processes_single.cpp)
endif()
spatialrel_add_app(spatialrel_eval)
# A depth scan of a tabletop to a scene file (perception.hpp).
spatialrel_add_app(spatialrel_segment)

# The imitation benchmark (a separate command, not a test); it defaults to
# the bundled model, as spatialrel_imitate does.
spatialrel_add_app(spatialrel_bench_imitation)
add_dependencies(spatialrel_bench_imitation spatialrel_bundled_model)
# The metric's ranking benchmark (a separate command, not a test).
spatialrel_add_app(spatialrel_bench_ranking)
add_dependencies(spatialrel_bench_ranking spatialrel_bundled_model)

# spatialrel_imitate parses its flags with CLI11 (header-only); poses.json
# and its --json are the library's (imitation_io.hpp), and its output files
# are committed together by the library's core::AtomicFileSet.
find_package(CLI11 2.1 CONFIG REQUIRED)
spatialrel_add_app(spatialrel_imitate)
target_link_libraries(spatialrel_imitate PRIVATE CLI11::CLI11)
target_include_directories(spatialrel_imitate PRIVATE ${PROJECT_SOURCE_DIR}/src)
add_dependencies(spatialrel_imitate spatialrel_bundled_model)
