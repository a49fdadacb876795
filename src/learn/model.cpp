#include "clearbag/learn/model.hpp"

#include <dlfcn.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "clearbag/core/errors.hpp"
#include "clearbag/core/fnv1a.hpp"
#include "clearbag/learn/edge_angle.hpp"
#include "model_impl.hpp"

namespace clearbag::learn {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr char kMagic[8] = {'C', 'B', 'M', 'O', 'D', 'E', 'L', '\n'};

std::uint64_t fnv1a(const std::string& a, const std::string& b) { return clearbag::fnv1a(b, clearbag::fnv1a(a)); }

json config_to_json(const LearnConfig& c) {
  return {{"architecture", architecture_name(c.architecture)},
          {"epochs", c.epochs},
          {"batch_size", c.batch_size},
          {"learning_rate", c.learning_rate},
          {"weight_decay", c.weight_decay},
          {"seed", c.seed},
          {"threads", c.threads},
          {"augment", c.augment},
          {"augment_flips", c.augment_flips},
          {"coord_channels", c.coord_channels},
          {"max_shift_px", c.max_shift_px},
          {"heatmap_sigma_px", c.heatmap_sigma_px},
          {"top_k", c.top_k},
          {"peak_min_distance_px", c.peak_min_distance_px},
          {"rank", ranking_name(c.rank)},
          {"angle_source", angle_source_name(c.angle_source)},
          {"test_time_flips", c.test_time_flips},
          {"snap_to_edge_px", c.snap_to_edge_px},
          {"hedge_temperature", c.hedge_temperature},
          {"hedge_confidence", c.hedge_confidence},
          {"hedge_shrink", c.hedge_shrink}};
}

// The training settings are metadata: keys missing from older files keep their defaults.
LearnConfig config_from_json(const json& j) {
  LearnConfig c;
  c.architecture = parse_architecture(j.at("architecture").get<std::string>());
  c.epochs = j.value("epochs", c.epochs);
  c.batch_size = j.value("batch_size", c.batch_size);
  c.learning_rate = j.value("learning_rate", c.learning_rate);
  c.weight_decay = j.value("weight_decay", c.weight_decay);
  c.seed = j.value("seed", c.seed);
  c.threads = j.value("threads", c.threads);
  c.augment = j.value("augment", c.augment);
  c.augment_flips = j.value("augment_flips", c.augment_flips);
  c.coord_channels = j.value("coord_channels", true);  // files from before the key had them
  c.max_shift_px = j.value("max_shift_px", c.max_shift_px);
  c.heatmap_sigma_px = j.value("heatmap_sigma_px", c.heatmap_sigma_px);
  c.top_k = j.value("top_k", c.top_k);
  c.peak_min_distance_px = j.value("peak_min_distance_px", c.peak_min_distance_px);
  if (j.contains("rank")) c.rank = parse_ranking(j.at("rank").get<std::string>());
  if (j.contains("angle_source"))
    c.angle_source = parse_angle_source(j.at("angle_source").get<std::string>());
  c.test_time_flips = j.value("test_time_flips", c.test_time_flips);
  c.snap_to_edge_px = j.value("snap_to_edge_px", c.snap_to_edge_px);
  c.hedge_temperature = j.value("hedge_temperature", c.hedge_temperature);
  c.hedge_confidence = j.value("hedge_confidence", c.hedge_confidence);
  c.hedge_shrink = j.value("hedge_shrink", c.hedge_shrink);
  return c;
}

json info_to_json(const ModelInfo& i) {
  return {{"architecture", architecture_name(i.architecture)},
          {"input_width", i.input_width},
          {"input_height", i.input_height},
          {"input_channels", i.input_channels},
          {"input_layout", "CHW: R, G, B, depth, depth_valid"},
          {"norm",
           {{"mean_rgb", i.stats.mean_rgb},
            {"std_rgb", i.stats.std_rgb},
            {"depth_mean_m", i.stats.depth_mean_m},
            {"depth_std_m", i.stats.depth_std_m}}},
          {"train_label_mean",
           {i.train_label_mean.u_px, i.train_label_mean.v_px, i.train_label_mean.theta_deg}},
          {"train_sessions", i.train_sessions},
          {"val_sessions", i.val_sessions},
          {"data_dir", i.data_dir},
          {"epochs", i.epochs},
          {"best_epoch", i.best_epoch},
          {"best_val_loss", i.best_val_loss},
          {"config", config_to_json(i.config)}};
}
// Version 2 files (ensembles) also name the further nets' seeds.
json info_to_json_v2(const ModelInfo& i) {
  json j = info_to_json(i);
  j["ensemble_seeds"] = i.ensemble_seeds;
  return j;
}

ModelInfo info_from_json(const json& j) {
  ModelInfo i;
  i.architecture = parse_architecture(j.at("architecture").get<std::string>());
  i.input_width = j.at("input_width");
  i.input_height = j.at("input_height");
  i.input_channels = j.at("input_channels");
  const json& n = j.at("norm");
  i.stats.mean_rgb = n.at("mean_rgb").get<std::array<float, 3>>();
  i.stats.std_rgb = n.at("std_rgb").get<std::array<float, 3>>();
  i.stats.depth_mean_m = n.at("depth_mean_m");
  i.stats.depth_std_m = n.at("depth_std_m");
  const auto m = j.at("train_label_mean").get<std::array<double, 3>>();
  i.train_label_mean = {m[0], m[1], m[2]};
  i.train_sessions = j.at("train_sessions").get<std::vector<int>>();
  i.val_sessions = j.at("val_sessions").get<std::vector<int>>();
  i.data_dir = j.at("data_dir");
  i.epochs = j.at("epochs");
  i.best_epoch = j.at("best_epoch");
  i.best_val_loss =
      j.at("best_val_loss").is_null() ? std::nan("") : j.at("best_val_loss").get<double>();
  i.config = config_from_json(j.at("config"));
  return i;
}

template <typename T>
void put(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}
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
    throw InputError("ensemble members must share the normalisation (train them on the same frames)");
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
  const std::string header =
      (ensemble ? info_to_json_v2(impl_->info) : info_to_json(impl_->info)).dump();
  const std::string payload = weights.str();
  std::string blob(kMagic, sizeof(kMagic));
  put<std::uint32_t>(blob, ensemble ? kModelFormatVersion : 1u);
  put<std::uint64_t>(blob, header.size());
  blob += header;
  put<std::uint64_t>(blob, payload.size());
  blob += payload;
  put<std::uint64_t>(blob, fnv1a(header, payload));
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
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": model file not found or not readable");
  const std::string blob((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t pos = 0;
  auto need = [&](std::size_t n, const char* what) {
    if (blob.size() - pos < n)
      throw InputError(path + ": model file truncated: expected " + std::to_string(n) +
                       " more bytes for " + what + " at offset " + std::to_string(pos) +
                       ", file has " + std::to_string(blob.size()));
  };
  auto get_u64 = [&](const char* what) {
    need(8, what);
    std::uint64_t v;
    std::memcpy(&v, blob.data() + pos, 8);
    pos += 8;
    return v;
  };
  need(sizeof(kMagic), "the magic");
  if (std::memcmp(blob.data(), kMagic, sizeof(kMagic)) != 0)
    throw InputError(
        path +
        ": not a clearbag model file (bad magic; expected a file written by clearbag train)");
  pos = sizeof(kMagic);
  need(4, "the format version");
  std::uint32_t version;
  std::memcpy(&version, blob.data() + pos, 4);
  pos += 4;
  if (version < 1 || version > kModelFormatVersion)
    throw InputError(path + ": model format version " + std::to_string(version) +
                     ", this clearbag reads versions 1 to " + std::to_string(kModelFormatVersion) +
                     " (retrain with clearbag train)");
  const std::uint64_t jn = get_u64("the header length");
  need(jn, "the JSON header");
  const std::string header = blob.substr(pos, jn);
  pos += jn;
  const std::uint64_t pn = get_u64("the weights length");
  need(pn, "the weights");
  const std::string payload = blob.substr(pos, pn);
  pos += pn;
  const std::uint64_t hash = get_u64("the checksum");
  if (hash != fnv1a(header, payload))
    throw InputError(path + ": model file corrupt (checksum mismatch)");
  if (pos != blob.size())
    throw InputError(path + ": model file has " + std::to_string(blob.size() - pos) +
                     " unexpected trailing bytes");
  ModelInfo info;
  try {
    const json hj = json::parse(header);
    info = info_from_json(hj);
    if (version >= 2) info.ensemble_seeds = hj.at("ensemble_seeds").get<std::vector<unsigned>>();
  } catch (const std::exception& e) {
    throw InputError(path + ": bad model header: " + e.what());
  }
  if (version >= 2 && (info.ensemble_seeds.empty() || info.architecture != Architecture::kHeatmap))
    throw InputError(path + ": bad model header: a version 2 file holds an ensemble of heatmap "
                     "nets (ensemble_seeds lists at least one)");
  if (info.input_width != kNetWidth || info.input_height != kNetHeight ||
      info.input_channels != kInputChannels)
    throw InputError(path + ": model input is " + std::to_string(info.input_channels) + "x" +
                     std::to_string(info.input_height) + "x" + std::to_string(info.input_width) +
                     ", this clearbag builds " + std::to_string(kInputChannels) + "x36x64 inputs");
  try {
    info.config.validate();
  } catch (const std::exception& e) {
    throw InputError(path + ": bad config in model header: " + e.what());
  }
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
