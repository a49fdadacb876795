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
option(CLEARBAG_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CLEARBAG_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; implies CLEARBAG_SANITIZE)" OFF)

# Where the real labelled frames live (tests that need them skip when the folder is absent).
set(CLEARBAG_REAL_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data/real_bags"
    CACHE PATH "Folder with the real labelled frames in the paper's npy format")

# Sanitizers for every target, ours and the tests (docs/reliability.md): a report aborts the
# process, so that a test or fuzz run fails on it. The fuzz targets need clang's libFuzzer; the
# libraries get its coverage instrumentation (fuzzer-no-link), harmless in the unit tests.
if(CLEARBAG_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CLEARBAG_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-15)")
  endif()
  set(CLEARBAG_SANITIZE ON)
endif()
if(CLEARBAG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
endif()
if(CLEARBAG_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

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
if(CLEARBAG_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(CLEARBAG_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
