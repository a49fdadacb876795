// The model file loader (learn/model_file.hpp), the layer that runs before LibTorch: magic,
// version, lengths, checksum and the JSON header. Each input is tried as it is and again with its
// checksum mended (a mutated header almost never matches its checksum, and the JSON behind it is
// what needs exercising). Whatever parses has the input size this clearbag builds, a valid config,
// finite normalisation, and serialises to bytes that parse to the same bytes again.
// The weights archive is LibTorch's format, read by LibTorch (not fuzzed here).
#include <cmath>
#include <cstring>

#include "clearbag/core/errors.hpp"
#include "clearbag/core/fnv1a.hpp"
#include "clearbag/learn/model_file.hpp"
#include "fuzz_util.hpp"

using namespace clearbag;

namespace {
void check(const std::string& bytes) {
  learn::ModelFile f;
  try {
    f = learn::parse_model_file(bytes, "fuzz.cbm");
  } catch (const InputError&) {
    return;
  }
  FUZZ_CHECK(f.version >= 1 && f.version <= learn::kModelFormatVersion);
  FUZZ_CHECK(f.info.input_width == learn::kNetWidth && f.info.input_height == learn::kNetHeight);
  FUZZ_CHECK(f.info.input_channels == learn::kInputChannels);
  f.info.config.validate();
  for (int k = 0; k < 3; ++k)
    FUZZ_CHECK(std::isfinite(f.info.stats.mean_rgb[k]) && f.info.stats.std_rgb[k] > 0);
  FUZZ_CHECK(f.info.stats.depth_std_m > 0 && std::isfinite(f.info.stats.depth_std_m));
  FUZZ_CHECK(f.version == 1 || !f.info.ensemble_seeds.empty());
  const std::string once = learn::serialize_model_file(f);
  const learn::ModelFile g = learn::parse_model_file(once, "fuzz-roundtrip.cbm");
  FUZZ_CHECK(g.weights == f.weights && g.version == f.version);
  FUZZ_CHECK(learn::serialize_model_file(g) == once);
}

// The input with its last 8 bytes replaced by the checksum its lengths imply, if they fit.
bool mend_checksum(std::string& b) {
  std::size_t pos = 12;
  std::uint64_t jn = 0, pn = 0;
  if (b.size() < pos + 8) return false;
  std::memcpy(&jn, b.data() + pos, 8);
  pos += 8;
  if (jn > b.size() - pos) return false;
  const std::string header = b.substr(pos, jn);
  pos += jn;
  if (b.size() - pos < 8) return false;
  std::memcpy(&pn, b.data() + pos, 8);
  pos += 8;
  if (pn > b.size() - pos || b.size() - pos - pn < 8) return false;
  const std::string weights = b.substr(pos, pn);
  pos += pn;
  const std::uint64_t h = fnv1a(weights, fnv1a(header));
  std::memcpy(b.data() + pos, &h, 8);
  return true;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_file("in.cbm", data, size);
  std::string bytes = learn::read_model_file_bytes(path);
  FUZZ_CHECK(bytes.size() == size);
  check(bytes);
  if (mend_checksum(bytes)) check(bytes);
  return 0;
}
