# clearbag_trials: the closed-loop trial written once against the interfaces (Camera, Robot,
# GraspPlanner, de-noiser, executor), outcome records, statistics, sweeps (parallel, resumable,
# shardable), reports. Simulator-free: the sweep machinery takes the trial as a function and the
# closed loop runs on any Camera and Robot, so both are tested without MuJoCo.
add_library(clearbag_trials
  outcome.cpp
  stats.cpp
  observations.cpp
  fit.cpp
  sweep.cpp
  report.cpp
  slurm.cpp
  closed_loop.cpp
)
add_library(clearbag::trials ALIAS clearbag_trials)
target_link_libraries(clearbag_trials PUBLIC clearbag_core clearbag_io clearbag_control clearbag_pipeline nlohmann_json::nlohmann_json
                                      PRIVATE opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads)
target_include_directories(clearbag_trials SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
clearbag_warnings(clearbag_trials)

# clearbag_trials_sim: the same trial in the MuJoCo world (fidelities full and pinch, ground-truth
# outcomes, recordings), the scripted pinch and its calibration, and the sim-verified data set. A second target so that clearbag_trials
# never depends on MuJoCo; built only when clearbag_sim is.
if(TARGET clearbag_sim)
  add_library(clearbag_trials_sim
    sim/pinch.cpp
    sim/calibration.cpp
    sim/sim_trial.cpp
    sim/trial_recording.cpp
    sim/sim_dataset.cpp
  )
  add_library(clearbag::trials_sim ALIAS clearbag_trials_sim)
  target_link_libraries(clearbag_trials_sim PUBLIC clearbag_trials clearbag_sim clearbag_vision
                                            PRIVATE opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads)
  if(TARGET opencv_videoio)  # grasp.avi next to strip.png in recordings
    target_link_libraries(clearbag_trials_sim PRIVATE opencv_videoio)
    target_compile_definitions(clearbag_trials_sim PRIVATE CLEARBAG_HAVE_VIDEOIO)
  endif()
  target_include_directories(clearbag_trials_sim SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  clearbag_warnings(clearbag_trials_sim)
endif()
