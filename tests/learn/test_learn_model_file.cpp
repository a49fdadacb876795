// The model file's layer before LibTorch (learn/model_file.hpp): size bound, lengths, metadata
// checks and the round trip.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "clearbag/core/errors.hpp"
#include "clearbag/core/fnv1a.hpp"
#include "clearbag/learn/model_file.hpp"
#include "common/test_util.hpp"

using namespace clearbag;
using namespace clearbag::learn;
namespace fs = std::filesystem;

namespace {
ModelFile small_file() {
  ModelFile f;
  f.info.train_sessions = {0, 1};
  f.info.val_sessions = {2};
  f.info.train_label_mean = {30.0, 18.0, 90.0};
  f.info.best_val_loss = 0.5;
  f.weights = "weights";
  return f;
}
}  // namespace

TEST(LearnModelFile, FileOverTheSizeBoundIsRefusedBeforeReading) {
  const auto d = test::temp_dir("model_file_big");
  const std::string p = (d / "big.cbm").string();
  std::ofstream(p, std::ios::binary) << serialize_model_file(small_file());
  fs::resize_file(p, kMaxModelFileBytes + 1);  // sparse: no disk used
  const std::string msg = test::input_error([&] { read_model_file_bytes(p); });
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("more than the 268435456"), std::string::npos) << msg;
}

TEST(LearnModelFile, LengthsClaimingMoreThanTheFileAreRefused) {
  std::string blob = serialize_model_file(small_file());
  const std::uint64_t huge = std::uint64_t(1) << 62;
  std::memcpy(blob.data() + 12, &huge, 8);  // the JSON header's length
  const std::string msg = test::input_error([&] { parse_model_file(blob, "m.cbm"); });
  EXPECT_NE(msg.find("m.cbm: model file truncated"), std::string::npos) << msg;
  EXPECT_NE(msg.find(std::to_string(huge)), std::string::npos) << msg;
}

TEST(LearnModelFile, SerializeParseRoundTripKeepsTheMetadataAndWeights) {
  const ModelFile f = small_file();
  const std::string blob = serialize_model_file(f);
  const ModelFile g = parse_model_file(blob, "m.cbm");
  EXPECT_EQ(g.version, 1u);
  EXPECT_EQ(g.weights, "weights");
  EXPECT_EQ(g.info.train_sessions, f.info.train_sessions);
  EXPECT_EQ(g.info.train_label_mean.u_px, 30.0);
  EXPECT_EQ(serialize_model_file(g), blob);
}

TEST(LearnModelFile, NonPositiveNormalisationOrNonFiniteLabelMeanIsRefused) {
  ModelFile f = small_file();
  f.info.stats.std_rgb[1] = 0.f;
  std::string msg = test::input_error([&] { parse_model_file(serialize_model_file(f), "m.cbm"); });
  EXPECT_NE(msg.find("m.cbm: bad model header: the normalisation"), std::string::npos) << msg;
  f = small_file();
  f.info.train_label_mean.v_px = std::numeric_limits<double>::infinity();  // JSON writes null
  msg = test::input_error([&] { parse_model_file(serialize_model_file(f), "m.cbm"); });
  EXPECT_NE(msg.find("m.cbm: bad model header"), std::string::npos) << msg;
}

TEST(LearnModelFile, IntegerFieldsOfTheHeaderTakeOnlyIntegersInRange) {
  // The header's JSON with a float where an integer belongs (a plain cast would be undefined).
  const std::string blob = serialize_model_file(small_file());
  const std::string from = "\"best_epoch\":0";
  for (const std::string to : {"\"best_epoch\":1e300", "\"best_epoch\":4294967296"}) {
    std::string header = blob.substr(20, blob.size() - 20 - 8 - 8 - 7);  // JSON, before weights
    const auto at = header.find(from);
    ASSERT_NE(at, std::string::npos) << header;
    header.replace(at, from.size(), to);
    ModelFile f = small_file();
    // Rebuild a file around the edited header with serialize_model_file's layout.
    std::string edited = blob.substr(0, 12);
    const std::uint64_t jn = header.size(), pn = f.weights.size();
    edited.append(reinterpret_cast<const char*>(&jn), 8);
    edited += header;
    edited.append(reinterpret_cast<const char*>(&pn), 8);
    edited += f.weights;
    const std::uint64_t h = fnv1a(f.weights, fnv1a(header));
    edited.append(reinterpret_cast<const char*>(&h), 8);
    const std::string msg = test::input_error([&] { parse_model_file(edited, "m.cbm"); });
    EXPECT_NE(msg.find("m.cbm: bad model header: best_epoch"), std::string::npos) << msg;
  }
}
