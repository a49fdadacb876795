#pragma once
/// The learned planners behind the GraspPlanner interface, so `clearbag detect --planner learned`,
/// the simulation and the ROS nodes use them unchanged.

#include <functional>
#include <memory>
#include <string>

#include "clearbag/io/grasp_planner.hpp"
#include "clearbag/learn/config.hpp"

namespace clearbag::learn {

/// Default model file: $CLEARBAG_MODEL if set, else $XDG_CACHE_HOME/clearbag/learned_heatmap.cbm
/// (~/.cache/clearbag/... without XDG_CACHE_HOME).
std::string default_model_path();

/// The default model that ships in the repository: models/heatmap_sim.cbm of the source tree
/// (the heatmap net trained on synthetic frames from `clearbag sim dataset`; docs/learn.md has the
/// command). It may be absent (then the default model is trained at first use).
std::string shipped_model_path();

/// Real labelled frames used to train the default model at first use: $CLEARBAG_REAL_DATA_DIR if
/// set, else the folder configured at build time (../shared/data/real_bags).
std::string default_training_data_dir();

/// The model to use when none is named. In order: $CLEARBAG_MODEL when set; else the shipped model
/// (shipped_model_path()) when it exists; else default_model_path(), and when that is missing it
/// trains the heatmap net on sessions 0-6 of default_training_data_dir() (validated on 7-8) and
/// writes it there (also when $CLEARBAG_MODEL names a missing file). Returns the path. Throws
/// InputError when neither a model nor the data is there.
std::string ensure_default_model(const std::function<void(const std::string&)>& log = {},
                                 const LearnConfig& config = {});

/// A learned planner from a model file (empty path: ensure_default_model()). Full frames are
/// cropped and resized as in training; proposals come back in the input frame's pixels, best
/// first, with scores, and mapped into W when the frame has a camera model. Throws InputError
/// naming the file when the model cannot be loaded.
std::unique_ptr<GraspPlanner> make_learned_planner(const std::string& model_path = "");

}  // namespace clearbag::learn
