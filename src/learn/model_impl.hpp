#pragma once
// Private to clearbag_learn: what GraspModel holds.
#include "clearbag/learn/model.hpp"
#include "nets.hpp"

namespace clearbag::learn {

struct GraspModel::Impl {
  ModelInfo info;
  std::shared_ptr<detail::GraspNet> net;
  /// Further heatmap nets of an ensemble (empty for one net): predictions average the
  /// probability maps and angle outputs of `net` and these.
  std::vector<std::shared_ptr<detail::GraspNet>> members;
};

}  // namespace clearbag::learn
