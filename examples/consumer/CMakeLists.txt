# A robot-software project that uses an installed spatialrel:
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.16)
project(spatialrel_consumer LANGUAGES CXX)

find_package(spatialrel 0.1 REQUIRED)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE spatialrel::spatialrel)
