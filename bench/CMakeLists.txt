find_package(benchmark REQUIRED)

function(spatialrel_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE spatialrel spatialrel_build_flags benchmark::benchmark
                        OpenMP::OpenMP_CXX)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
endfunction()
spatialrel_add_benchmark(projection_bench projection_bench.cpp)
spatialrel_add_benchmark(nn_bench nn_bench.cpp)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  # The AMX ceiling, measured beside the network (run only where AMX is).
  target_sources(nn_bench PRIVATE amx_peak.cpp)
  set_source_files_properties(amx_peak.cpp PROPERTIES COMPILE_OPTIONS "-mamx-tile;-mamx-bf16")
  target_compile_definitions(nn_bench PRIVATE SPATIALREL_BENCH_AMX_PEAK)
endif()
# The oracle with the library's kd-tree and CGAL hull against PCL's kd-tree
# and the former hand-written hull (kept in baseline/ for this comparison).
find_package(PCL 1.13 REQUIRED COMPONENTS kdtree)
spatialrel_add_benchmark(oracle_bench oracle_bench.cpp baseline/alternatives.cpp)
target_include_directories(oracle_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(oracle_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(oracle_bench PRIVATE ${PCL_KDTREE_LIBRARIES})
target_compile_definitions(oracle_bench PRIVATE SPATIALREL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
spatialrel_add_benchmark(feasibility_bench feasibility_bench.cpp)
target_compile_definitions(feasibility_bench PRIVATE SPATIALREL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
