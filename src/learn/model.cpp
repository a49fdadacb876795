#include "clearbag/learn/model.hpp"

#include <dlfcn.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "clearbag/core/errors.hpp"
#include "clearbag/learn/edge_angle.hpp"
#include "clearbag/learn/model_file.hpp"
#include "model_impl.hpp"

namespace clearbag::learn {

namespace fs = std::filesystem;

namespace {
// Keeps glibc's malloc from handing the network's temporaries back to the kernel after every
// forward pass. By default a freed block above the (dynamic) mmap threshold is unmapped and free
// memory at the top of the heap above the trim threshold is trimmed, so the next pass faults the
// same pages in again: about 560 page faults per batch of four (2.2 MB), which took 8-12 ms of CPU
// per pass on the shared VM (about 15 us per fault) instead of 2 ms. Fixed thresholds of 32 MiB
// keep up to that much freed memory in the process for reuse. Once per process; other C
// libraries are left as they are.
void keep_freed_memory_for_reuse() {
#if defined(__GLIBC__)
  static const bool done = [] {
    constexpr int kBytes = 32 << 20;
    mallopt(M_MMAP_THRESHOLD, kBytes);
    mallopt(M_TRIM_THRESHOLD, kBytes);
    return true;
  }();
  (void)done;
#endif
}
}  // namespace

GraspModel::GraspModel(const ModelInfo& info) : impl_(std::make_unique<Impl>()) {
  keep_freed_memory_for_reuse();
  impl_->info = info;
  torch::manual_seed(info.config.seed);
  LearnConfig c = info.config;
  c.architecture = info.architecture;
  impl_->net = detail::make_net(c);
  impl_->net->eval();
}
GraspModel::~GraspModel() = default;
GraspModel::GraspModel(GraspModel&&) noexcept = default;
GraspModel& GraspModel::operator=(GraspModel&&) noexcept = default;

const ModelInfo& GraspModel::info() const { return impl_->info; }
ModelInfo& GraspModel::mutable_info() { return impl_->info; }
GraspModel::Impl& GraspModel::impl() { return *impl_; }

long GraspModel::parameter_count() const {
  long n = 0;
  for (const auto& p : impl_->net->parameters()) n += long(p.numel());
  for (const auto& m : impl_->members)
    for (const auto& p : m->parameters()) n += long(p.numel());
  return n;
}

int GraspModel::ensemble_size() const { return 1 + int(impl_->members.size()); }

void GraspModel::add_member(GraspModel&& other) {
  const ModelInfo& a = impl_->info;
  const ModelInfo& b = other.impl_->info;
  if (a.architecture != Architecture::kHeatmap || b.architecture != Architecture::kHeatmap)
    throw InputError("an ensemble holds heatmap nets only");
  if (a.stats.mean_rgb != b.stats.mean_rgb || a.stats.std_rgb != b.stats.std_rgb ||
      a.stats.depth_mean_m != b.stats.depth_mean_m || a.stats.depth_std_m != b.stats.depth_std_m)
    throw InputError(
        "ensemble members must share the normalisation (train them on the same frames)");
  if (a.config.coord_channels != b.config.coord_channels)
    throw InputError("ensemble members must all have or all lack the coordinate channels");
  impl_->members.push_back(other.impl_->net);
  for (auto& m : other.impl_->members) impl_->members.push_back(m);
  impl_->info.ensemble_seeds.push_back(b.config.seed);
  for (unsigned s : b.ensemble_seeds) impl_->info.ensemble_seeds.push_back(s);
}

void GraspModel::save(const std::string& path) const {
  // One net: format version 1. An ensemble: version 2, its nets as
  // sub-archives member0, member1, ... of the weights payload.
  const bool ensemble = !impl_->members.empty();
  std::ostringstream weights;
  {
    torch::serialize::OutputArchive archive;
    if (!ensemble) {
      impl_->net->save(archive);
    } else {
      for (std::size_t k = 0; k <= impl_->members.size(); ++k) {
        torch::serialize::OutputArchive sub;
        (k == 0 ? impl_->net : impl_->members[k - 1])->save(sub);
        archive.write("member" + std::to_string(k), sub);
      }
    }
    archive.save_to(weights);
  }
  ModelFile file;
  file.version = ensemble ? kModelFormatVersion : 1u;
  file.info = impl_->info;
  file.weights = weights.str();
  const std::string blob = serialize_model_file(file);
  const fs::path p(path);
  if (p.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
  }
  // Write to a temporary file and rename, so a crash never leaves a half-written model.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot open model file for writing");
    out.write(blob.data(), std::streamsize(blob.size()));
    if (!out) throw InputError(path + ": failed writing the model file");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw InputError(path + ": cannot move the model file into place: " + ec.message());
}

GraspModel GraspModel::load(const std::string& path) {
  ModelFile file = parse_model_file(read_model_file_bytes(path), path);
  const ModelInfo& info = file.info;
  const std::string& payload = file.weights;
  GraspModel model(info);
  try {
    std::istringstream ws(payload);
    torch::serialize::InputArchive archive;
    archive.load_from(ws);
    if (info.ensemble_seeds.empty()) {
      model.impl_->net->load(archive);
    } else {
      LearnConfig c = info.config;
      c.architecture = info.architecture;
      for (std::size_t k = 0; k <= info.ensemble_seeds.size(); ++k) {
        torch::serialize::InputArchive sub;
        archive.read("member" + std::to_string(k), sub);
        auto net = k == 0 ? model.impl_->net : detail::make_net(c);
        net->load(sub);
        net->eval();
        if (k > 0) model.impl_->members.push_back(net);
      }
    }
  } catch (const std::exception& e) {
    std::string what = e.what();
    if (const auto nl = what.find('\n'); nl != std::string::npos) what = what.substr(0, nl);
    throw InputError(path + ": weights do not match the " + architecture_name(info.architecture) +
                     " architecture: " + what);
  }
  model.impl_->net->eval();
  return model;
}

std::vector<GraspProposal> GraspModel::predict(const NetFrame& frame) {
  return predict_batch({frame}).front();
}

std::vector<std::vector<GraspProposal>> GraspModel::predict_batch(
    const std::vector<NetFrame>& frames) {
  if (frames.empty()) return {};
  c10::InferenceMode inference;  // no autograd bookkeeping at all
  impl_->net->eval();
  const auto x = detail::make_batch_input(frames, impl_->info.stats);
  const LearnConfig& c = impl_->info.config;
  const bool heatmap = impl_->info.architecture == Architecture::kHeatmap;
  torch::Tensor out;
  if (!heatmap) {
    out = impl_->net->forward(x);
  } else {
    std::vector<torch::Tensor> outs;
    for (std::size_t k = 0; k <= impl_->members.size(); ++k) {
      detail::GraspNet& net = k == 0 ? *impl_->net : *impl_->members[k - 1];
      net.eval();
      outs.push_back(c.test_time_flips ? detail::forward_with_flips(net, x)
                                       : net.forward(detail::to_inference_layout(x)));
    }
    out = detail::average_heatmap_outputs(outs);
  }
  std::vector<bool> hedged;
  auto result = detail::decode(impl_->info.architecture, out, c, &hedged);
  if (heatmap && c.hedge_shrink > 0) {
    const Eigen::Vector2d mean(impl_->info.train_label_mean.u_px,
                               impl_->info.train_label_mean.v_px);
    for (std::size_t i = 0; i < result.size(); ++i)
      if (hedged[i]) {
        auto& uv = result[i].front().uv_px;
        uv = (1 - c.hedge_shrink) * uv + c.hedge_shrink * mean;
      }
  }
  if (heatmap && (c.angle_source == AngleSource::kEdge || c.snap_to_edge_px > 0))
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const EdgeField field = edge_field(frames[i].color_bgr);
      for (auto& p : result[i]) {
        if (c.snap_to_edge_px > 0) p.uv_px = snap_to_edge(field, p.uv_px, c.snap_to_edge_px);
        if (c.angle_source == AngleSource::kEdge)
          if (const auto t = edge_tangent_rad(field, p.uv_px)) p.theta_image_rad = *t;
      }
    }
  return result;
}

}  // namespace clearbag::learn

namespace clearbag::learn {

void set_num_threads(int n) {
  n = std::max(1, n);
  torch::set_num_threads(n);
  // OpenBLAS (Debian's libopenblas0-pthread, picked by the libblas alternative) keeps its own
  // thread pool, which LibTorch's setting does not reach: set it too when it is the BLAS loaded.
  using SetThreads = void (*)(int);
  if (auto f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(n);
}

std::string torch_build_info() {
  std::string s = torch::show_config();
  // Which libblas the dynamic linker resolved (Debian's alternatives pick OpenBLAS when installed).
  std::ifstream maps("/proc/self/maps");
  std::string line, blas;
  while (std::getline(maps, line)) {
    const auto p = line.find('/');
    if (p == std::string::npos) continue;
    const std::string lib = line.substr(p);
    if ((lib.find("blas") != std::string::npos) && blas.find(lib) == std::string::npos)
      blas += "  " + lib + "\n";
  }
  return s + "loaded BLAS libraries:\n" + blas;
}

}  // namespace clearbag::learn
