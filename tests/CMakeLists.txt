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
