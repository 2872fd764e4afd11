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
# The oracle with the library's kd-tree and hull against the hand-written
# ones they replaced (kept in baseline/ for this comparison only).
spatialrel_add_benchmark(oracle_bench oracle_bench.cpp baseline/handwritten.cpp)
target_include_directories(oracle_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(oracle_bench PRIVATE SPATIALREL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
