# A small project outside clearbag that uses the installed libraries, as another project would:
#   cmake -S tests/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<clearbag install prefix>
# tests/consumer/run_consumer_test.cmake installs clearbag to a temporary prefix and builds this.
cmake_minimum_required(VERSION 3.22)
project(clearbag_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(clearbag 0.1 REQUIRED COMPONENTS control)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE clearbag::control)
