# Installs the build tree into a scratch prefix, builds examples/consumer
# against the installed CMake package and runs it, so the export cannot rot.
add_test(NAME install.ConsumerBuildsAgainstInstalledPackage
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/examples/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
                 -DGENERATOR=${CMAKE_GENERATOR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consume.cmake)
set_tests_properties(install.ConsumerBuildsAgainstInstalledPackage PROPERTIES
                     TIMEOUT 300 PASS_REGULAR_EXPRESSION "consumer ok")
