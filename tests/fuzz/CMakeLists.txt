# libFuzzer targets, one per reader of outside input (docs/reliability.md). Built with
# -DCLEARBAG_FUZZ=ON (clang): every target links libFuzzer and runs under ASan + UBSan.
#
# Per target: the executable in build/fuzz/, and a CTest test (label fuzz) that runs the target
# over its committed corpus tests/fuzz/corpus/<target>/ (seeds from the project's writers,
# made by scripts/make_fuzz_corpus.sh, and the inputs of every defect the fuzzing found).
# scripts/fuzz.sh runs them for longer.

set(CLEARBAG_FUZZ_TARGETS)
function(clearbag_fuzz_target name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  clearbag_warnings(${name})
  add_test(NAME fuzz_corpus.${name}
           COMMAND ${name} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz_corpus.${name} PROPERTIES LABELS fuzz TIMEOUT 300)
  set(CLEARBAG_FUZZ_TARGETS ${CLEARBAG_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

clearbag_fuzz_target(fuzz_npy)
target_link_libraries(fuzz_npy PRIVATE clearbag_io)
clearbag_fuzz_target(fuzz_paper_dataset)
target_link_libraries(fuzz_paper_dataset PRIVATE clearbag_io)
clearbag_fuzz_target(fuzz_rgbd_image)
target_link_libraries(fuzz_rgbd_image PRIVATE clearbag_io)
clearbag_fuzz_target(fuzz_classical_config)
target_link_libraries(fuzz_classical_config PRIVATE clearbag_vision)
clearbag_fuzz_target(fuzz_border_config)
target_link_libraries(fuzz_border_config PRIVATE clearbag_vision)
clearbag_fuzz_target(fuzz_control_config)
target_link_libraries(fuzz_control_config PRIVATE clearbag_control nlohmann_json::nlohmann_json)
# The model file's layer before LibTorch (learn/model_file.hpp) with the learn config it checks:
# built from those two sources, so the target needs neither LibTorch nor the rest of learn.
if(CLEARBAG_WITH_LEARN)
  clearbag_fuzz_target(fuzz_model_file ${PROJECT_SOURCE_DIR}/src/learn/model_file.cpp
                       ${PROJECT_SOURCE_DIR}/src/learn/config.cpp)
  target_link_libraries(fuzz_model_file PRIVATE clearbag_io nlohmann_json::nlohmann_json)
endif()
if(TARGET clearbag_sim)
  clearbag_fuzz_target(fuzz_sim_state)
  target_link_libraries(fuzz_sim_state PRIVATE clearbag_sim)
endif()
if(TARGET clearbag_trials)
  clearbag_fuzz_target(fuzz_trial_records)
  target_link_libraries(fuzz_trial_records PRIVATE clearbag_trials)
endif()
# The ROS conversions, built from their sources against the ROS headers and libraries that the
# ros module found (the module's nodes and the rest of its library are not needed).
if(TARGET clearbag_ros)
  get_target_property(ros_includes clearbag_ros INTERFACE_INCLUDE_DIRECTORIES)
  get_target_property(ros_links clearbag_ros INTERFACE_LINK_LIBRARIES)
  list(FILTER ros_links EXCLUDE REGEX "^clearbag_")
  clearbag_fuzz_target(fuzz_ros_conversions ${PROJECT_SOURCE_DIR}/src/ros/conversions.cpp
                       ${PROJECT_SOURCE_DIR}/src/ros/intera_gripper.cpp)
  add_dependencies(fuzz_ros_conversions clearbag_ros_msgs)
  target_include_directories(fuzz_ros_conversions SYSTEM PRIVATE ${ros_includes})
  target_link_libraries(fuzz_ros_conversions PRIVATE clearbag_io nlohmann_json::nlohmann_json
                        ${ros_links})
endif()

# The seed writer: the project's own writers make one or more valid inputs per target
# (scripts/make_fuzz_corpus.sh). A plain program (no libFuzzer).
add_executable(clearbag_fuzz_corpus make_corpus.cpp ${PROJECT_SOURCE_DIR}/src/learn/model_file.cpp
               ${PROJECT_SOURCE_DIR}/src/learn/config.cpp)
target_include_directories(clearbag_fuzz_corpus PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(clearbag_fuzz_corpus PRIVATE clearbag_vision clearbag_control clearbag_trials
                      clearbag_sim nlohmann_json::nlohmann_json)
if(TARGET clearbag_ros)
  target_sources(clearbag_fuzz_corpus PRIVATE ${PROJECT_SOURCE_DIR}/src/ros/conversions.cpp
                 ${PROJECT_SOURCE_DIR}/src/ros/intera_gripper.cpp)
  add_dependencies(clearbag_fuzz_corpus clearbag_ros_msgs)
  target_include_directories(clearbag_fuzz_corpus SYSTEM PRIVATE ${ros_includes})
  target_link_libraries(clearbag_fuzz_corpus PRIVATE ${ros_links})
  target_compile_definitions(clearbag_fuzz_corpus PRIVATE CLEARBAG_FUZZ_HAVE_ROS)
endif()

add_custom_target(fuzz DEPENDS ${CLEARBAG_FUZZ_TARGETS} clearbag_fuzz_corpus)
