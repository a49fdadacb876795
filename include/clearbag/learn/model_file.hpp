#pragma once
/// The model file's layout (learn/model.hpp) without the weights' contents: read, checked and
/// written here before LibTorch sees a byte, so that a corrupt or hostile file is refused with an
/// InputError naming it, and so that the fuzz target of the model file runs without LibTorch.

#include <cstdint>
#include <string>

#include "clearbag/learn/model.hpp"

namespace clearbag::learn {

/// The largest model file read [bytes]: far above any net clearbag trains (the shipped heatmap
/// model is about 0.3 MB), far below what would strain memory. A larger file is refused before
/// it is read.
inline constexpr std::uint64_t kMaxModelFileBytes = 256ull << 20;

/// A model file's parts: format version, metadata and the LibTorch weights archive (opaque here).
struct ModelFile {
  unsigned version = 1;
  ModelInfo info;
  std::string weights;
};

/// Reads the whole file at `path` (refusing one over kMaxModelFileBytes before reading it).
/// Throws InputError naming the path.
std::string read_model_file_bytes(const std::string& path);

/// Parses and checks a model file's bytes: magic, version, lengths, checksum, the JSON header
/// (every field, the config's ranges, finite normalisation with positive deviations, the input
/// size this clearbag builds). Throws InputError naming `path` on the first problem.
ModelFile parse_model_file(const std::string& bytes, const std::string& path);

/// The bytes of a model file (the inverse of parse_model_file).
std::string serialize_model_file(const ModelFile& file);

}  // namespace clearbag::learn
