// The model file's layout and metadata (learn/model_file.hpp): everything a load checks before
// LibTorch reads the weights.
#include "clearbag/learn/model_file.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "clearbag/core/errors.hpp"
#include "clearbag/core/fnv1a.hpp"

namespace clearbag::learn {

using nlohmann::json;

namespace {
constexpr char kMagic[8] = {'C', 'B', 'M', 'O', 'D', 'E', 'L', '\n'};

std::uint64_t fnv1a(const std::string& a, const std::string& b) {
  return clearbag::fnv1a(b, clearbag::fnv1a(a));
}

// get<int> of a JSON float is a plain cast, undefined beyond the type's range (1e300): integer
// fields must be JSON integers that fit.
template <typename T>
T integer(const json& v, const std::string& key) {
  const bool fits =
      v.is_number_unsigned()
          ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())
          : v.is_number_integer() &&
                v.get<std::int64_t>() >= std::int64_t(std::numeric_limits<T>::min()) &&
                v.get<std::int64_t>() <= std::int64_t(std::numeric_limits<T>::max());
  if (!fits)
    throw InputError(key + ": expected an integer in the range of its type, got " + v.dump());
  return static_cast<T>(v.is_number_unsigned() ? v.get<std::uint64_t>() : v.get<std::int64_t>());
}
template <typename T>
T integer_or(const json& j, const std::string& key, T fallback) {
  return j.is_object() && j.contains(key) ? integer<T>(j.at(key), key) : fallback;
}
template <typename T>
std::vector<T> integers(const json& v, const std::string& key) {
  if (!v.is_array()) throw InputError(key + ": expected an array of integers, got " + v.dump());
  std::vector<T> out;
  for (const json& e : v) out.push_back(integer<T>(e, key));
  return out;
}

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
  c.epochs = integer_or(j, "epochs", c.epochs);
  c.batch_size = integer_or(j, "batch_size", c.batch_size);
  c.learning_rate = j.value("learning_rate", c.learning_rate);
  c.weight_decay = j.value("weight_decay", c.weight_decay);
  c.seed = integer_or(j, "seed", c.seed);
  c.threads = integer_or(j, "threads", c.threads);
  c.augment = j.value("augment", c.augment);
  c.augment_flips = j.value("augment_flips", c.augment_flips);
  c.coord_channels = j.value("coord_channels", true);  // files from before the key had them
  c.max_shift_px = integer_or(j, "max_shift_px", c.max_shift_px);
  c.heatmap_sigma_px = j.value("heatmap_sigma_px", c.heatmap_sigma_px);
  c.top_k = integer_or(j, "top_k", c.top_k);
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
  i.input_width = integer<int>(j.at("input_width"), "input_width");
  i.input_height = integer<int>(j.at("input_height"), "input_height");
  i.input_channels = integer<int>(j.at("input_channels"), "input_channels");
  const json& n = j.at("norm");
  i.stats.mean_rgb = n.at("mean_rgb").get<std::array<float, 3>>();
  i.stats.std_rgb = n.at("std_rgb").get<std::array<float, 3>>();
  i.stats.depth_mean_m = n.at("depth_mean_m");
  i.stats.depth_std_m = n.at("depth_std_m");
  const auto m = j.at("train_label_mean").get<std::array<double, 3>>();
  i.train_label_mean = {m[0], m[1], m[2]};
  i.train_sessions = integers<int>(j.at("train_sessions"), "train_sessions");
  i.val_sessions = integers<int>(j.at("val_sessions"), "val_sessions");
  i.data_dir = j.at("data_dir");
  i.epochs = integer<int>(j.at("epochs"), "epochs");
  i.best_epoch = integer<int>(j.at("best_epoch"), "best_epoch");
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

bool finite_positive(float x) { return std::isfinite(x) && x > 0.f; }
}  // namespace

std::string read_model_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": model file not found or not readable");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path + ": cannot determine the model file's size");
  if (static_cast<std::uint64_t>(size) > kMaxModelFileBytes)
    throw InputError(path + ": model file is " + std::to_string(size) + " bytes, more than the " +
                     std::to_string(kMaxModelFileBytes) + " this clearbag reads");
  in.seekg(0);
  std::string blob(static_cast<std::size_t>(size), '\0');
  in.read(blob.data(), size);
  if (in.gcount() != size) throw InputError(path + ": read error in the model file");
  return blob;
}

ModelFile parse_model_file(const std::string& blob, const std::string& path) {
  std::size_t pos = 0;
  auto need = [&](std::uint64_t n, const char* what) {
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
  ModelFile file;
  file.version = version;
  file.weights = blob.substr(pos, pn);
  pos += pn;
  const std::uint64_t hash = get_u64("the checksum");
  if (hash != fnv1a(header, file.weights))
    throw InputError(path + ": model file corrupt (checksum mismatch)");
  if (pos != blob.size())
    throw InputError(path + ": model file has " + std::to_string(blob.size() - pos) +
                     " unexpected trailing bytes");
  ModelInfo& info = file.info;
  try {
    const json hj = json::parse(header);
    info = info_from_json(hj);
    if (version >= 2)
      info.ensemble_seeds = integers<unsigned>(hj.at("ensemble_seeds"), "ensemble_seeds");
  } catch (const std::exception& e) {
    throw InputError(path + ": bad model header: " + e.what());
  }
  if (version >= 2 && (info.ensemble_seeds.empty() || info.architecture != Architecture::kHeatmap))
    throw InputError(path +
                     ": bad model header: a version 2 file holds an ensemble of heatmap "
                     "nets (ensemble_seeds lists at least one)");
  if (info.input_width != kNetWidth || info.input_height != kNetHeight ||
      info.input_channels != kInputChannels)
    throw InputError(path + ": model input is " + std::to_string(info.input_channels) + "x" +
                     std::to_string(info.input_height) + "x" + std::to_string(info.input_width) +
                     ", this clearbag builds " + std::to_string(kInputChannels) + "x36x64 inputs");
  const NormStats& n = info.stats;
  bool norm_ok = std::isfinite(n.depth_mean_m) && finite_positive(n.depth_std_m);
  for (int k = 0; k < 3; ++k)
    norm_ok = norm_ok && std::isfinite(n.mean_rgb[k]) && finite_positive(n.std_rgb[k]);
  const GraspLabel& m = info.train_label_mean;
  if (!(std::isfinite(m.u_px) && std::isfinite(m.v_px) && std::isfinite(m.theta_deg)))
    throw InputError(path + ": bad model header: train_label_mean must be finite");
  if (!norm_ok)
    throw InputError(path +
                     ": bad model header: the normalisation statistics must be finite "
                     "with positive standard deviations");
  try {
    info.config.validate();
  } catch (const std::exception& e) {
    throw InputError(path + ": bad config in model header: " + e.what());
  }
  return file;
}

std::string serialize_model_file(const ModelFile& file) {
  const std::string header =
      (file.version >= 2 ? info_to_json_v2(file.info) : info_to_json(file.info)).dump();
  std::string blob(kMagic, sizeof(kMagic));
  put<std::uint32_t>(blob, file.version);
  put<std::uint64_t>(blob, header.size());
  blob += header;
  put<std::uint64_t>(blob, file.weights.size());
  blob += file.weights;
  put<std::uint64_t>(blob, fnv1a(header, file.weights));
  return blob;
}

}  // namespace clearbag::learn
