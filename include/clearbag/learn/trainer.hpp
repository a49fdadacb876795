#pragma once
/// Training a grasp network on labelled sessions, with validation, best-checkpoint selection and a
/// training curve; and cross-validation by session.

#include <functional>
#include <string>
#include <vector>

#include "clearbag/io/paper_dataset.hpp"
#include "clearbag/learn/config.hpp"
#include "clearbag/learn/metrics.hpp"
#include "clearbag/learn/model.hpp"

namespace clearbag::learn {

/// One epoch's losses (the architecture's own loss: L1 for paper, spatial cross-entropy plus angle
/// loss for heatmap).
struct EpochRecord {
  int epoch = 0;          ///< 1-based
  double train_loss = 0;  ///< mean over the epoch's batches (augmented frames)
  double val_loss = 0;    ///< on the validation frames, no augmentation; NaN without validation
  double seconds = 0;     ///< wall time of the epoch [s]
};

/// Called after every epoch (for the progress bar).
using EpochCallback = std::function<void(const EpochRecord&, int total_epochs, bool is_best)>;

/// Labelled network-size frames of some sessions.
struct LabelledSet {
  std::vector<NetFrame> frames;
  std::vector<GraspLabel> labels;
  std::vector<int> sessions;  ///< which sessions they came from
};

/// Preprocesses sessions (to_net_frame) into a set; sessions without labels throw InputError.
LabelledSet make_labelled_set(const std::vector<Session>& sessions);

/// Mean label: x and y averaged, θ as the circular mean of 2θ, halved (undirected angles).
GraspLabel mean_label(const std::vector<GraspLabel>& labels);

/// Result of a training run: the model holding the best-validation weights (the last epoch's when
/// there is no validation set) and the curve.
struct TrainResult {
  GraspModel model;
  std::vector<EpochRecord> curve;
};

/// Trains config.architecture on `train` (validated on `val`, which may be empty). Normalisation
/// statistics and the label mean come from `train`. Deterministic for a seed with threads = 1.
/// Throws ConfigError for a bad config and InputError for an empty training set.
TrainResult train_model(const LabelledSet& train, const LabelledSet& val, const LearnConfig& config,
                        const EpochCallback& on_epoch = {});

/// The architecture's loss (as in training, no augmentation) of the model on a whole set.
double evaluate_loss(GraspModel& model, const LabelledSet& set);

/// Writes the curve as CSV (epoch, train_loss, val_loss, seconds).
void write_curve_csv(const std::string& path, const std::vector<EpochRecord>& curve);
/// Draws the curve (train and validation loss against epoch, best epoch marked) as a PNG.
void write_curve_png(const std::string& path, const std::vector<EpochRecord>& curve,
                     const std::string& title);

}  // namespace clearbag::learn
