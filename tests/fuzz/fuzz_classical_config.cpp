// The classical planner's JSON config file (vision/classical_config.hpp): what loads passes
// validate(), and to_json -> from_json gives the same config.
#include <nlohmann/json.hpp>

#include "clearbag/core/errors.hpp"
#include "clearbag/vision/classical_config.hpp"
#include "fuzz_util.hpp"

using namespace clearbag;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_file("classical.json", data, size);
  vision::ClassicalConfig c;
  try {
    c = vision::load_classical_config(path);
  } catch (const InputError&) {
    return 0;
  }
  c.validate();  // throws (uncaught: a crash) when a loaded config is out of range
  const nlohmann::json j = vision::to_json(c);
  FUZZ_CHECK(vision::to_json(vision::classical_config_from_json(j)) == j);
  return 0;
}
