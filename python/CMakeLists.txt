# The Python package spatialrel (docs/python.md): the extension module
# spatialrel._core over the library, and the package's Python files.
#
# Two ways in:
#  * pip install . (scikit-build-core, pyproject.toml): SKBUILD is set; the
#    library is built static into the module and only the component "python"
#    is installed into the wheel: spatialrel/{__init__.py, _paths.py,
#    _core*.so, data/default.srm}.
#  * the normal build (SPATIALREL_BUILD_PYTHON): the same layout is put
#    together in <build>/python/spatialrel, which tests/python runs against
#    (PYTHONPATH=<build>/python).
#
# pybind11 rather than nanobind: Debian 12 packages pybind11 2.10 with its
# Eigen and numpy support (pybind11-dev, python3-pybind11), so the normal
# build needs nothing from outside the distribution; nanobind is not
# packaged there. pip's isolated build takes pybind11 from PyPI.
find_package(Python 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

set(SPATIALREL_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/spatialrel CACHE INTERNAL
    "The built package spatialrel (its parent goes on PYTHONPATH)")

pybind11_add_module(spatialrel_python MODULE
  src/module.cpp src/scene.cpp src/projection.cpp src/model.cpp src/relation.cpp
  src/imitation.cpp src/data.cpp)
set_target_properties(spatialrel_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${SPATIALREL_PYTHON_PACKAGE_DIR})
target_link_libraries(spatialrel_python PRIVATE spatialrel spatialrel_build_flags OpenMP::OpenMP_CXX)
target_compile_definitions(spatialrel_python PRIVATE SPATIALREL_VERSION="${PROJECT_VERSION}")
# pybind11's own headers are included as system headers by its target;
# the C++ library's defaults (-Wall -Wextra) apply to the binding sources.

set(python_files __init__.py _paths.py)
set(copied)
foreach(file ${python_files})
  add_custom_command(OUTPUT ${SPATIALREL_PYTHON_PACKAGE_DIR}/${file}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/spatialrel/${file}
            ${SPATIALREL_PYTHON_PACKAGE_DIR}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/spatialrel/${file})
  list(APPEND copied ${SPATIALREL_PYTHON_PACKAGE_DIR}/${file})
endforeach()
add_custom_command(OUTPUT ${SPATIALREL_PYTHON_PACKAGE_DIR}/data/default.srm
  COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/data/models/default.srm
          ${SPATIALREL_PYTHON_PACKAGE_DIR}/data/default.srm
  DEPENDS ${PROJECT_SOURCE_DIR}/data/models/default.srm
  COMMENT "Copying the bundled model into the build tree's Python package")
list(APPEND copied ${SPATIALREL_PYTHON_PACKAGE_DIR}/data/default.srm)
add_custom_target(spatialrel_python_files ALL DEPENDS ${copied})
add_dependencies(spatialrel_python spatialrel_python_files)

if(SKBUILD)
  # Keep the static library's symbols inside the module.
  target_link_options(spatialrel_python PRIVATE "LINKER:--exclude-libs,ALL")
  install(TARGETS spatialrel_python LIBRARY DESTINATION spatialrel COMPONENT python)
  install(FILES ${PROJECT_SOURCE_DIR}/data/models/default.srm DESTINATION spatialrel/data COMPONENT python)
else()
  # The overhead benchmark's C++ side (bench/python_overhead.py).
  add_executable(spatialrel_python_overhead_bench ${PROJECT_SOURCE_DIR}/bench/python_overhead_bench.cpp)
  target_link_libraries(spatialrel_python_overhead_bench PRIVATE spatialrel spatialrel_build_flags)
  # What the tests need of the interpreter, said at configure time rather
  # than as a failing test only.
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy, pytest"
                  RESULT_VARIABLE python_test_modules OUTPUT_QUIET ERROR_QUIET)
  if(NOT python_test_modules EQUAL 0)
    message(WARNING "${Python_EXECUTABLE} cannot import numpy and pytest: the test python.pytest "
                    "will fail. Install python3-numpy and python3-pytest (scripts/install_deps.sh) "
                    "or configure with -DPython_EXECUTABLE=<a Python that has them>.")
  endif()
endif()
