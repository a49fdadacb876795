#pragma once
// Private to clearbag_learn: what GraspModel holds.
#include "clearbag/learn/model.hpp"
#include "nets.hpp"

namespace clearbag::learn {

struct GraspModel::Impl {
  ModelInfo info;
  std::shared_ptr<detail::GraspNet> net;
};

}  // namespace clearbag::learn
