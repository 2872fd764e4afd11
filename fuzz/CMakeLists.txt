# libFuzzer targets for every reader of outside input (scripts/fuzz.sh).
#
# Configured on its own with Clang (CC=clang-14 CXX=clang++-14 cmake
# -DSPATIALREL_FUZZ=ON), which the top-level CMakeLists.txt turns into "build
# only this folder": the readers' sources are compiled here once more with
# -fsanitize=fuzzer-no-link,address,undefined, instead of the whole library,
# which would add the CGAL generator, the oracle and the training code to
# every fuzz build for nothing. A source the readers start to need fails the
# link of these targets (scripts/test.sh builds them), so the list cannot
# silently rot.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SPATIALREL_FUZZ needs Clang (libFuzzer): CC=clang-14 CXX=clang++-14")
endif()

set(_sanitize -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

add_library(spatialrel_readers STATIC
  ${PROJECT_SOURCE_DIR}/src/core/error.cpp
  ${PROJECT_SOURCE_DIR}/src/core/atomic_file.cpp
  ${PROJECT_SOURCE_DIR}/src/geometry/pcd_io.cpp
  ${PROJECT_SOURCE_DIR}/src/geometry/mesh_io.cpp
  ${PROJECT_SOURCE_DIR}/src/geometry/scene.cpp
  ${PROJECT_SOURCE_DIR}/src/data/dataset.cpp
  # A dataset's depth-camera views (views.tsv, views/*.pcd) are read as
  # scans and rendered with the camera model.
  ${PROJECT_SOURCE_DIR}/src/data/views.cpp
  ${PROJECT_SOURCE_DIR}/src/perception/scan_io.cpp
  ${PROJECT_SOURCE_DIR}/src/perception/camera.cpp
  # The model file's reader builds a Network and an Optimizer from what it
  # read. The kernels are the portable ones only (no run-time dispatch to
  # AVX units): the targets never run the network.
  ${PROJECT_SOURCE_DIR}/src/nn/architecture.cpp
  ${PROJECT_SOURCE_DIR}/src/nn/engine.cpp
  ${PROJECT_SOURCE_DIR}/src/nn/engine_bf16.cpp
  ${PROJECT_SOURCE_DIR}/src/nn/kernels_dispatch.cpp
  ${PROJECT_SOURCE_DIR}/src/nn/kernels_generic.cpp
  ${PROJECT_SOURCE_DIR}/src/nn/layers.cpp
  ${PROJECT_SOURCE_DIR}/src/nn/loss.cpp
  ${PROJECT_SOURCE_DIR}/src/nn/model_file.cpp
  ${PROJECT_SOURCE_DIR}/src/nn/network.cpp
  ${PROJECT_SOURCE_DIR}/src/nn/optimizer.cpp
  # Model files keep the projection options they were trained with, checked
  # by ProjectionOptions::IsValid.
  ${PROJECT_SOURCE_DIR}/src/projection/projector.cpp)
target_compile_features(spatialrel_readers PUBLIC cxx_std_17)
target_include_directories(spatialrel_readers PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_include_directories(spatialrel_readers SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_compile_options(spatialrel_readers PRIVATE -fsanitize=fuzzer-no-link ${_sanitize})
target_link_libraries(spatialrel_readers
  PUBLIC Eigen3::Eigen ${_sanitize}
  PRIVATE spatialrel_build_flags OpenMP::OpenMP_CXX ${PCL_LIBRARIES} ${OpenCV_LIBS} assimp::assimp)

# spatialrel_fuzz_target(NAME SOURCE [DEFINITIONS...])
function(spatialrel_fuzz_target name source)
  add_executable(${name} ${source})
  target_compile_definitions(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${_sanitize})
  target_link_libraries(${name} PRIVATE spatialrel_readers spatialrel_build_flags -fsanitize=fuzzer)
endfunction()

spatialrel_fuzz_target(fuzz_scene_pcd_ascii fuzz_load_scene.cpp SPATIALREL_FUZZ_PCD_DATA="ascii")
spatialrel_fuzz_target(fuzz_scene_pcd_binary fuzz_load_scene.cpp SPATIALREL_FUZZ_PCD_DATA="binary")
spatialrel_fuzz_target(fuzz_scene_pcd_compressed fuzz_load_scene.cpp
                       SPATIALREL_FUZZ_PCD_DATA="binary_compressed")
spatialrel_fuzz_target(fuzz_object_ply fuzz_load_object_ply.cpp)
spatialrel_fuzz_target(fuzz_model fuzz_load_model.cpp)
spatialrel_fuzz_target(fuzz_dataset_scenes fuzz_dataset_scenes.cpp)
spatialrel_fuzz_target(fuzz_dataset_labels fuzz_dataset_labels.cpp)
spatialrel_fuzz_target(fuzz_dataset_split fuzz_dataset_split.cpp)

# Writes the seed corpora with the library's own writers (fuzz/make_seeds.cpp);
# run by `scripts/fuzz.sh --seeds`, its output is committed in fuzz/corpus/.
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE spatialrel_readers spatialrel_build_flags)
