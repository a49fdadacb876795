# One test executable per module, tests/<module>/*.cpp, registered with CTest.
function(clearbag_add_tests module)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(test_${module} ${srcs})
  target_link_libraries(test_${module} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_${module} PRIVATE
    CLEARBAG_REAL_DATA_DIR="${CLEARBAG_REAL_DATA_DIR}"
    CLEARBAG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CLEARBAG_CLI="$<TARGET_FILE:clearbag>")
  target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(module MATCHES "^(cli|learn|ros)$")
    add_dependencies(test_${module} clearbag)  # these tests run the clearbag binary
  endif()
  # The ros tests measure rates and latencies on loopback: they run alone, not beside other tests.
  set(schedule "")
  if(module STREQUAL "ros")
    set(schedule RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module} ${schedule})
endfunction()

clearbag_add_tests(core clearbag_core opencv_calib3d)  # OpenCV: the reference for the distortion
clearbag_add_tests(io clearbag_io)
clearbag_add_tests(vision clearbag_vision)
clearbag_add_tests(control clearbag_control)
clearbag_add_tests(pipeline clearbag_pipeline clearbag_vision)
clearbag_add_tests(cli clearbag_vision nlohmann_json::nlohmann_json)
clearbag_add_tests(planners clearbag_planners clearbag_vision)
if(TARGET clearbag_learn)
  target_compile_definitions(test_planners PRIVATE CLEARBAG_HAVE_LEARN)
endif()
if(TARGET clearbag_learn)
  find_package(Torch REQUIRED)  # as src/learn does; its variables are scoped to that folder
  clearbag_add_tests(learn clearbag_learn nlohmann_json::nlohmann_json ${TORCH_LIBRARIES})
  # test_learn_nets.cpp checks the private network code (src/learn/nets.hpp) against references.
  target_include_directories(test_learn PRIVATE ${PROJECT_SOURCE_DIR}/src/learn)
  target_compile_options(test_learn PRIVATE ${TORCH_CXX_FLAGS})
endif()
if(TARGET clearbag_sim)
  # clearbag_trials (built with sim): the calibration test's Wilson interval (trials/stats.hpp).
  clearbag_add_tests(sim clearbag_sim clearbag_vision clearbag_trials)
  if(TARGET clearbag_trials_sim)
    # The scripted pinch and the calibration (trials side: they drive the arm with the executor's
    # motions) exercise the physics in test_world.cpp and test_calibration.cpp.
    target_link_libraries(test_sim PRIVATE clearbag_trials_sim)
    # Long (about 40 scripted pinches): the calibration table of the code against the real
    # observations. Not in the default run: `ctest -C long -L sim_long`.
    add_test(NAME sim_long.CalibrationTableReproducesTheRealObservations
             COMMAND test_sim --gtest_filter=SimCalibration.CalibrationTableReproducesTheRealObservations
             CONFIGURATIONS long)
    set_tests_properties(sim_long.CalibrationTableReproducesTheRealObservations PROPERTIES
                         ENVIRONMENT CLEARBAG_SIM_LONG=1 LABELS sim_long TIMEOUT 3600)
  endif()
endif()
if(TARGET clearbag_trials)
  clearbag_add_tests(trials clearbag_trials clearbag_vision)
  if(TARGET clearbag_trials_sim)
    # The simulated trials' tests (tests/trials/test_sim_trial.cpp) build only with the simulator.
    target_link_libraries(test_trials PRIVATE clearbag_trials_sim)
    target_compile_definitions(test_trials PRIVATE CLEARBAG_HAVE_SIM)
  endif()
endif()
if(TARGET clearbag_calib)
  set(calib_libs clearbag_calib clearbag_control)
  if(TARGET clearbag_calib_sim)
    list(APPEND calib_libs clearbag_calib_sim)
  endif()
  clearbag_add_tests(calib ${calib_libs} opencv_imgcodecs)
  if(TARGET clearbag_calib_sim)
    target_compile_definitions(test_calib PRIVATE CLEARBAG_HAVE_CALIB_SIM)
  endif()
endif()
if(TARGET clearbag_ros)
  clearbag_add_tests(ros clearbag_ros)
  # The ROS tests start the node binaries and the clearbag CLI.
  add_dependencies(test_ros clearbag clearbag_vision_node clearbag_control_node clearbag_sim_node)
  if(TARGET clearbag_trials_sim)
    # EndToEnd.LockstepTrialThroughRos...: the in-process sim trial to compare with.
    target_link_libraries(test_ros PRIVATE clearbag_trials_sim)
    target_compile_definitions(test_ros PRIVATE CLEARBAG_ROS_HAVE_SIM)
    # Long (about 5 min): the paper's loop through ROS in lock-step against the in-process sim
    # trial, seeds 0-2. Not in the default run: `ctest -C long -L ros_long`.
    add_test(NAME ros_long.LockstepTrialThroughRosEndsAsClearbagSimTrialForSeeds0To2
             COMMAND test_ros --gtest_filter=EndToEnd.LockstepTrialThroughRosEndsAsClearbagSimTrialForSeeds0To2
             CONFIGURATIONS long)
    set_tests_properties(ros_long.LockstepTrialThroughRosEndsAsClearbagSimTrialForSeeds0To2 PROPERTIES
                         ENVIRONMENT CLEARBAG_ROS_LONG=1 LABELS ros_long RUN_SERIAL TRUE TIMEOUT 1800)
    # Long: the lock-step ROS trial against the in-process one on 5+ seeds with 3+ successes
    # (short loop). `ctest -C long -L ros_long`.
    add_test(NAME ros_long.LockstepTrialThroughRosEqualsTheInProcessTrialOnFiveSeedsWithThreeSuccesses
             COMMAND test_ros --gtest_filter=EndToEnd.LockstepTrialThroughRosEqualsTheInProcessTrialOnFiveSeedsWithThreeSuccesses
             CONFIGURATIONS long)
    set_tests_properties(ros_long.LockstepTrialThroughRosEqualsTheInProcessTrialOnFiveSeedsWithThreeSuccesses PROPERTIES
                         ENVIRONMENT CLEARBAG_ROS_LONG=1 LABELS ros_long RUN_SERIAL TRUE TIMEOUT 3600)
  endif()
endif()

# Packaging: install this build into a temporary prefix and build tests/consumer (a project that
# uses find_package(clearbag) and clearbag::control) against it.
add_test(NAME Packaging.ConsumerBuildsAgainstTheInstalledTree
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_BINARY_DIR}/consumer_test -DGENERATOR=${CMAKE_GENERATOR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(Packaging.ConsumerBuildsAgainstTheInstalledTree PROPERTIES LABELS packaging TIMEOUT 600)

# The Python helpers in scripts/ whose output the docs quote (tests/scripts/test_scripts.py, stdlib
# only), one test per script: `ctest -L scripts`.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  foreach(script_case SeedTable JoinDatasets CompareRecords ClusterProjection LookSearch
                      BallShading NpyFile)
    add_test(NAME Scripts.${script_case}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_scripts.py ${script_case})
    set_tests_properties(Scripts.${script_case} PROPERTIES LABELS scripts TIMEOUT 120)
  endforeach()
else()
  message(STATUS "No Python 3 interpreter: the scripts/ tests (tests/scripts/test_scripts.py) are not registered")
endif()

# A real single-node Slurm cluster (slurm-wlm and munge, started in a temporary folder): a sweep
# submitted with --slurm, one task cancelled and resubmitted, the merge equal to a local run.
# `ctest -L slurm`; skips (exit 77) where Slurm cannot be started. About 2-3 min on 2 cores.
if(TARGET clearbag_trials_sim)
  add_test(NAME Cluster.SlurmSweepWithAKilledTaskResubmittedMergesToTheLocalResult
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cluster/slurm_cluster_test.sh $<TARGET_FILE:clearbag>)
  set_tests_properties(Cluster.SlurmSweepWithAKilledTaskResubmittedMergesToTheLocalResult PROPERTIES
                       LABELS slurm SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 600)
endif()
