find_package(benchmark REQUIRED)

function(spatialrel_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE spatialrel spatialrel_build_flags benchmark::benchmark
                        OpenMP::OpenMP_CXX)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
endfunction()
spatialrel_add_benchmark(projection_bench projection_bench.cpp)
spatialrel_add_benchmark(nn_bench nn_bench.cpp)
