cmake_minimum_required(VERSION 3.16)
# PCL's VTK configuration needs the C language enabled.
project(spatialrel VERSION 0.1.0 LANGUAGES C CXX)

option(BUILD_SHARED_LIBS "Build libspatialrel as a shared library" ON)
option(SPATIALREL_BUILD_APPS "Build the command-line tools" ON)
option(SPATIALREL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SPATIALREL_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SPATIALREL_NATIVE "Compile with -march=native (local builds; not portable)" OFF)
option(SPATIALREL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (any UB fails)" OFF)
option(SPATIALREL_FUZZ "Build only the libFuzzer targets of fuzz/ (needs Clang; scripts/fuzz.sh)" OFF)
# The Python package (python/, docs/python.md): SPATIALREL_BUILD_PYTHON.
include(python/option.cmake)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(GNUInstallDirs)
# Installed tools find the installed library next to them.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(PCL 1.13 REQUIRED COMPONENTS common io)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(assimp 5.2 REQUIRED)
find_package(CGAL 5.5 REQUIRED)
find_package(Ceres 2.1 REQUIRED)
# Bullet (the feasibility simulation): Debian's pkg-config file `bullet` is
# the single-precision build.
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
# JSON (poses.json in the library, spatialrel_imitate): header-only.
find_package(nlohmann_json 3.2 CONFIG REQUIRED)
# MPI for data-parallel training (spatialrel_train under mpirun); optional.
find_package(MPI COMPONENTS CXX QUIET)
option(SPATIALREL_MPI "Build spatialrel_train with MPI (data-parallel training)" ${MPI_CXX_FOUND})
if(SPATIALREL_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "SPATIALREL_MPI is ON but no MPI for C++ was found (Debian: apt-get install "
                      "libopenmpi-dev), or configure with -DSPATIALREL_MPI=OFF")
elseif(SPATIALREL_MPI)
  message(STATUS "MPI ${MPI_CXX_VERSION} found: spatialrel_train runs data-parallel under mpirun "
                 "(${MPIEXEC_EXECUTABLE})")
else()
  message(STATUS "SPATIALREL_MPI is OFF (MPI for C++ not found, or turned off): spatialrel_train "
                 "runs as one process; install libopenmpi-dev for data-parallel training")
endif()

# Flags shared by every target of this project (not exported).
add_library(spatialrel_build_flags INTERFACE)
target_compile_options(spatialrel_build_flags INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unused-parameter>)
if(SPATIALREL_NATIVE)
  target_compile_options(spatialrel_build_flags INTERFACE -march=native)
endif()

if(SPATIALREL_SANITIZE)
  # -fno-sanitize-recover: undefined behaviour aborts the test instead of
  # printing a line that a passing test would hide. Every target of the
  # project links the shared flags (the library privately, at build time).
  set(_spatialrel_sanitize -fsanitize=address,undefined -fno-sanitize-recover=undefined
      -fno-omit-frame-pointer)
  # -g1: line tables only, enough for the reports' stack traces.
  target_compile_options(spatialrel_build_flags INTERFACE ${_spatialrel_sanitize} -g1)
  target_link_options(spatialrel_build_flags INTERFACE ${_spatialrel_sanitize})
endif()

if(SPATIALREL_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()

add_subdirectory(src)

if(SPATIALREL_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(SPATIALREL_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(SPATIALREL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SPATIALREL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# --- installation and the CMake package -------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS spatialrel EXPORT spatialrelTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/spatialrel DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.hpp")
# The bundled metric, where spatialrel_imitate looks for it by default.
install(FILES data/models/default.srm DESTINATION ${CMAKE_INSTALL_DATADIR}/spatialrel/models)
install(EXPORT spatialrelTargets NAMESPACE spatialrel::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/spatialrel)
configure_package_config_file(cmake/spatialrelConfig.cmake.in
  ${PROJECT_BINARY_DIR}/spatialrelConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/spatialrel)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/spatialrelConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/spatialrelConfig.cmake
              ${PROJECT_BINARY_DIR}/spatialrelConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/spatialrel)
