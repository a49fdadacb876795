# clearbag_trials: closed-loop trials, sweeps (parallel, resumable, shardable), reports, and
# sim-verified data sets. The sweep machinery takes the trial as a function, so it is tested
# without the simulator.
add_library(clearbag_trials
  outcome.cpp
  stats.cpp
  sweep.cpp
  report.cpp
)
add_library(clearbag::trials ALIAS clearbag_trials)
target_link_libraries(clearbag_trials PUBLIC clearbag_core nlohmann_json::nlohmann_json
                                      PRIVATE opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads)
target_include_directories(clearbag_trials SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
clearbag_warnings(clearbag_trials)
