cmake_minimum_required(VERSION 3.22)
project(clearbag VERSION 0.1.0 LANGUAGES CXX)

# clearbag: vision and control for grasping clear plastic bags.
# One library target per module (src/<module>), public headers under include/clearbag/<module>.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CLEARBAG_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CLEARBAG_BUILD_BENCHMARKS "Build the Google Benchmark programs in bench/" OFF)
option(CLEARBAG_WITH_LEARN "Build the LibTorch learned planners (module learn)" ON)
option(CLEARBAG_WITH_SIM "Build the MuJoCo simulation (modules sim, trials)" ON)
option(CLEARBAG_WITH_ROS "Build the ROS 1 nodes (module ros)" OFF)

# Where the real labelled frames live (tests that need them skip when the folder is absent).
set(CLEARBAG_REAL_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data/real_bags"
    CACHE PATH "Folder with the real labelled frames in the paper's npy format")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(Threads REQUIRED)

# Warnings for our own targets only.
function(clearbag_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
endfunction()

# Modules, in dependency order.
add_subdirectory(src/core)
add_subdirectory(src/io)
add_subdirectory(src/vision)
add_subdirectory(src/control)
if(CLEARBAG_WITH_LEARN)
  add_subdirectory(src/learn)
endif()
add_subdirectory(src/planners)  # every planner by name (the learned one when learn is built)
if(CLEARBAG_WITH_SIM)
  add_subdirectory(src/sim)
  add_subdirectory(src/trials)
endif()
add_subdirectory(src/calib)  # camera-to-robot calibration (OpenCV calib3d; aruco when installed)
if(CLEARBAG_WITH_ROS)
  add_subdirectory(src/ros)
endif()
add_subdirectory(src/cli)

if(CLEARBAG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(CLEARBAG_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
