find_package(GTest REQUIRED)
include(GoogleTest)

# spatialrel_add_test(NAME SOURCES...): one GoogleTest binary, its tests
# registered with CTest one by one as <binary>.<suite>.<test>, so
# `ctest -R io_test` selects one binary. Tests may include internal headers from
# src/ and the helpers in tests/support/.
function(spatialrel_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE spatialrel spatialrel_build_flags
                        GTest::gtest GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    SPATIALREL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SPATIALREL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # Binaries that read files from the source tree (through
  # support/fixtures.hpp) carry the label "fixtures": scripts/test.sh reruns
  # them against a fresh clone outside this folder tree.
  set(labels unit)
  foreach(source ${ARGN})
    file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${source} text)
    if(text MATCHES "support/fixtures\\.hpp")
      set(labels fixtures)
    endif()
  endforeach()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${name}."
                       PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=2" LABELS ${labels})
endfunction()

add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(projection)
add_subdirectory(nn)
add_subdirectory(metric)
add_subdirectory(imitation)
if(SPATIALREL_BUILD_APPS)
  add_subdirectory(apps)
endif()
add_subdirectory(install)
add_subdirectory(data)
add_subdirectory(synth)
add_subdirectory(relation)
add_subdirectory(physics)
add_subdirectory(perception)
add_subdirectory(benchmark)

# The Python package's tests (tests/python/, pytest), against the package the
# build puts together in <build>/python; a module that does not import fails
# the run. They read data/ from the source tree (SPATIALREL_TEST_SOURCE_DIR
# moves them to a clone, as the "fixtures" label promises) and the tools of
# this build.
if(SPATIALREL_BUILD_PYTHON)
  get_filename_component(python_path ${SPATIALREL_PYTHON_PACKAGE_DIR} DIRECTORY)
  set(python_test_env "PYTHONPATH=${python_path}" "OMP_NUM_THREADS=2" "PYTHONDONTWRITEBYTECODE=1")
  if(SPATIALREL_BUILD_APPS)
    list(APPEND python_test_env "SPATIALREL_SCENE_APP=$<TARGET_FILE:spatialrel_scene>"
                                "SPATIALREL_IMITATE_APP=$<TARGET_FILE:spatialrel_imitate>")
  endif()
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python.pytest PROPERTIES ENVIRONMENT "${python_test_env}" LABELS "python;fixtures")
endif()
