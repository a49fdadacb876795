#pragma once
/// A trained grasp network with everything needed to run it: architecture, input size,
/// normalisation statistics and weights. LibTorch is hidden behind a pimpl.
///
/// Model file format, little-endian (version 1 for one net; version 2 for an ensemble: its JSON
/// header also lists `ensemble_seeds` and the weights payload holds one sub-archive per net,
/// member0, member1, ...; one net is written as version 1):
///   8 bytes  magic "CBMODEL\n"
///   4 bytes  uint32 format version (kModelFormatVersion)
///   8 bytes  uint64 length J of the JSON header
///   J bytes  JSON: architecture, input_width, input_height, input_channels, norm statistics,
///            training label mean, training summary, config
///   8 bytes  uint64 length P of the weights payload
///   P bytes  LibTorch serialized parameters (torch::serialize::OutputArchive)
///   8 bytes  uint64 FNV-1a hash of the JSON header and the payload
/// Reading checks every field and throws InputError naming the file and what is wrong.

#include <memory>
#include <string>
#include <vector>

#include "clearbag/core/grasp.hpp"
#include "clearbag/io/paper_dataset.hpp"
#include "clearbag/learn/config.hpp"
#include "clearbag/learn/preprocess.hpp"

namespace clearbag::learn {

inline constexpr unsigned kModelFormatVersion = 2;  ///< the newest format read and written

/// What a model file records besides its weights.
struct ModelInfo {
  Architecture architecture = Architecture::kHeatmap;
  int input_width = kNetWidth;    ///< [px]
  int input_height = kNetHeight;  ///< [px]
  int input_channels = kInputChannels;
  NormStats stats;  ///< normalisation of the inputs, from the training frames
  GraspLabel
      train_label_mean;  ///< mean training label (x, y px; θ the circular mean of 2θ, halved)
  std::vector<int> train_sessions, val_sessions;  ///< sessions it was trained / validated on
  std::string data_dir;                           ///< where they were read from
  int epochs = 0, best_epoch = 0;  ///< epochs run, and the one whose weights were kept
  double best_val_loss = 0;        ///< validation loss of the kept weights
  LearnConfig config;              ///< the settings it was trained with
  /// Seeds of the further nets of an ensemble (GraspModel::add_member), trained like the first
  /// with these seeds; empty for one net.
  std::vector<unsigned> ensemble_seeds;
};

/// A network and its metadata. Not thread-safe: one model per thread.
class GraspModel {
 public:
  /// A freshly initialised network (weights from LibTorch's generator, seeded with
  /// info.config.seed).
  explicit GraspModel(const ModelInfo& info);
  ~GraspModel();
  GraspModel(GraspModel&&) noexcept;
  GraspModel& operator=(GraspModel&&) noexcept;
  GraspModel(const GraspModel&) = delete;
  GraspModel& operator=(const GraspModel&) = delete;

  /// Reads a model file; throws InputError naming `path` when it is missing, not a clearbag model,
  /// of another format version, truncated, corrupt (hash mismatch) or inconsistent.
  static GraspModel load(const std::string& path);
  /// Writes the model file (creating parent folders); throws InputError naming `path` on failure.
  void save(const std::string& path) const;

  const ModelInfo& info() const;
  ModelInfo& mutable_info();

  /// Ranked grasps for one network-size frame, best first, in pixels at 64x36; angles in [0, pi)
  /// counter-clockwise on screen. The paper net returns one; the heatmap net up to config.top_k
  /// peaks of its quality map, scored by their share of the quality map's mass (0..1).
  std::vector<GraspProposal> predict(const NetFrame& frame);
  /// The same for a batch (faster per frame).
  std::vector<std::vector<GraspProposal>> predict_batch(const std::vector<NetFrame>& frames);

  /// Makes this model an ensemble by adding `other`'s nets: predictions then average the nets'
  /// probability maps and (cos 2θ, sin 2θ) outputs before decoding (one forward pass per net).
  /// Both must be heatmap nets with the same normalisation statistics; throws InputError otherwise.
  void add_member(GraspModel&& other);
  /// Nets in the model (1 unless add_member was used).
  int ensemble_size() const;

  /// Number of trainable parameters (of all nets).
  long parameter_count() const;

  struct Impl;
  Impl& impl();  ///< for the trainer, inside the module

 private:
  std::unique_ptr<Impl> impl_;
};

/// Sets LibTorch's intra-op thread count (1 for the benchmarks and for deterministic training).
void set_num_threads(int n);
/// LibTorch's build configuration (BLAS, OpenMP, ...) and the BLAS library actually loaded, for
/// `clearbag bench` and the docs.
std::string torch_build_info();

}  // namespace clearbag::learn
