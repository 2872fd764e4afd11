# The option SPATIALREL_BUILD_PYTHON (included by the top CMakeLists.txt
# before its subfolders). The Python package (python/, docs/python.md) is
# built by default when pybind11 and Python's headers are found, except in
# sanitizer builds (an instrumented module cannot be loaded by an
# uninstrumented interpreter); `pip install .` (scikit-build-core) forces it.
if(SKBUILD)
  set(SPATIALREL_BUILD_PYTHON ON CACHE BOOL "Build the Python package spatialrel" FORCE)
  return()
endif()

# The interpreter: the first python3 on PATH that imports numpy and pytest
# (the module's functions and its tests need them), else FindPython's
# choice. A python3 of pyenv or conda ahead of the system's often lacks
# them. -DPython_EXECUTABLE=... decides instead.
if(NOT DEFINED Python_EXECUTABLE AND NOT DEFINED CACHE{Python_EXECUTABLE})
  string(REPLACE ":" ";" _spatialrel_path "$ENV{PATH}")
  foreach(_spatialrel_dir IN LISTS _spatialrel_path)
    if(NOT _spatialrel_python AND EXISTS "${_spatialrel_dir}/python3")
      execute_process(COMMAND "${_spatialrel_dir}/python3" -c "import numpy, pytest"
                      RESULT_VARIABLE _spatialrel_rc OUTPUT_QUIET ERROR_QUIET)
      if(_spatialrel_rc EQUAL 0)
        set(_spatialrel_python "${_spatialrel_dir}/python3")
      endif()
    endif()
  endforeach()
  if(_spatialrel_python)
    set(Python_EXECUTABLE "${_spatialrel_python}" CACHE FILEPATH "The Python of the package spatialrel")
  endif()
endif()

find_package(Python 3.8 QUIET COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG QUIET)
if(Python_FOUND AND pybind11_FOUND AND NOT SPATIALREL_SANITIZE)
  set(_spatialrel_python_default ON)
else()
  set(_spatialrel_python_default OFF)
endif()
option(SPATIALREL_BUILD_PYTHON "Build the Python package spatialrel (needs pybind11-dev, python3-dev)"
       ${_spatialrel_python_default})
