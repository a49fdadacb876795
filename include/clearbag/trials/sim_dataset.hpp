#pragma once
/// Synthetic training data in the paper's npy format whose labels are verified in the simulator
/// (target clearbag_trials_sim).
///
/// Per sample k (seed first_seed + k): the seed's settled bag, one rendered 1280x720 frame, and
/// candidate grasps (the planner's ranked proposals on that frame plus the highest raised crease by
/// ground truth). Each candidate is tried from the same saved MuJoCo state (restore, then the
/// scripted pinch of sim/pinch.hpp: physical descent, closure, 25 cm lift, 2 s hold); the labels
/// are the candidates that lifted the bag, ranked by the share of film lifted. Session k holds the
/// frame as the paper's data frame (the centre quarter resized to 64x36) and the best label; all
/// successful labels, ranked, and every candidate's result go beside it in labels_k.json. A
/// label's pixel is the grasp point on the grasp plane seen by the camera, so the camera model's
/// pixel_to_world() on it gives the grasp back. Resumable: samples with a labels_k.json are skipped
/// (written atomically and last, so a sample killed half-way is made again; docs/cluster.md).

#include <functional>
#include <string>
#include <vector>

#include "clearbag/io/paper_dataset.hpp"
#include "clearbag/trials/sim_trial.hpp"

namespace clearbag::trials {

/// Settings of `clearbag sim dataset`. validate() throws ConfigError naming the field.
struct DatasetConfig {
  int n = 10;                       ///< samples (seeds first_seed .. first_seed + n - 1)
  std::uint64_t first_seed = 1000;  ///< apart from the sweep seeds by default
  std::string out_dir = "out/dataset";
  std::string bags = "mixed";  ///< "flat", "crumpled" or "mixed" (even seeds flat, odd crumpled)
  std::string tips = "tape";   ///< tips the labels are verified with
  std::string planner = "classical";  ///< proposes candidates
  int max_candidates = 3;             ///< planner proposals tried per sample (plus the crease)
  bool full_frames = false;           ///< also write full_k.png (the 1280x720 colour frame)
  std::string cache_dir;              ///< settled states ("" = none; see SimTrialConfig::cache_dir)
  int shard_index = 0;  ///< make only the samples k with k % shard_count == shard_index
  int shard_count = 1;
  sim::SimConfig world;  ///< everything but bag, tips and seed
  void validate() const;
};

/// Data-frame pixel [px, 64x36] of a full-frame pixel [px, 1280x720] and back (centre quarter,
/// 1/10).
Eigen::Vector2d full_to_data_px(const Eigen::Vector2d& uv_full);
Eigen::Vector2d data_to_full_px(const Eigen::Vector2d& uv_data);

/// Whether the sample whose labels file is `labels_path` is finished: the file exists and is a
/// labels record (a JSON object with a status). Resume skips exactly these samples.
bool dataset_sample_done(const std::string& labels_path);

/// What one sample gave.
struct DatasetSampleResult {
  std::uint64_t seed = 0;
  int candidates = 0, successes = 0;
  bool skipped = false;  ///< already in the folder (resume)
};

/// Makes the data set; `progress(done, total, last)` after each sample. Returns per-sample results.
std::vector<DatasetSampleResult> make_sim_dataset(
    const DatasetConfig& config, const PlannerFactory& planners,
    const std::function<void(int, int, const DatasetSampleResult&)>& progress = {});

}  // namespace clearbag::trials
