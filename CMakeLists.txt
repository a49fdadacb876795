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
add_subdirectory(src/pipeline)  # the grasp pipeline every robot runs (core, io, control)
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
add_subdirectory(bench)  # the benchmark suite's rows (the CLI's `clearbag bench`) and programs
add_subdirectory(src/cli)

# --- install and export: find_package(clearbag) gives clearbag::<module> ------------------------
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(CLEARBAG_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/clearbag)
# Every library of every module folder, exported as clearbag::<module> (clearbag_core ->
# clearbag::core). A library whose public include path lies in the build tree (the ROS module's
# generated messages) is built for this tree only and not exported.
set(CLEARBAG_EXPORTED_TARGETS)
set(CLEARBAG_EXPORTED_MODULES)
get_property(clearbag_subdirs DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTY SUBDIRECTORIES)
foreach(dir IN LISTS clearbag_subdirs)
  if(NOT dir MATCHES "/src/")
    continue()  # bench/: the benchmark suite is not part of the installed libraries
  endif()
  get_property(dir_targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS dir_targets)
    get_target_property(type ${t} TYPE)
    if(NOT type MATCHES "^(STATIC|SHARED)_LIBRARY$" OR NOT t MATCHES "^clearbag_")
      continue()
    endif()
    get_target_property(includes ${t} INTERFACE_INCLUDE_DIRECTORIES)
    if(includes AND "${includes}" MATCHES "^${CMAKE_BINARY_DIR}|;${CMAKE_BINARY_DIR}")
      continue()
    endif()
    string(REGEX REPLACE "^clearbag_" "" module ${t})
    set_target_properties(${t} PROPERTIES EXPORT_NAME ${module})
    list(APPEND CLEARBAG_EXPORTED_TARGETS ${t})
    list(APPEND CLEARBAG_EXPORTED_MODULES ${module})
  endforeach()
endforeach()
install(TARGETS ${CLEARBAG_EXPORTED_TARGETS} EXPORT clearbagTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS clearbag RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/clearbag DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT clearbagTargets NAMESPACE clearbag:: DESTINATION ${CLEARBAG_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/clearbagConfig.cmake.in ${CMAKE_BINARY_DIR}/clearbagConfig.cmake
                              INSTALL_DESTINATION ${CLEARBAG_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/clearbagConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/clearbagConfig.cmake ${CMAKE_BINARY_DIR}/clearbagConfigVersion.cmake
        DESTINATION ${CLEARBAG_INSTALL_CMAKEDIR})

if(CLEARBAG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(CLEARBAG_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

