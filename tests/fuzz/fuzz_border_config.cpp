// The border planner's JSON config file (vision/border_planner.hpp): what loads passes
// validate(), and to_json -> from_json gives the same config.
#include <nlohmann/json.hpp>

#include "clearbag/core/errors.hpp"
#include "clearbag/vision/border_planner.hpp"
#include "fuzz_util.hpp"

using namespace clearbag;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_file("border.json", data, size);
  vision::BorderConfig c;
  try {
    c = vision::load_border_config(path);
  } catch (const InputError&) {
    return 0;
  }
  c.validate();
  const nlohmann::json j = vision::to_json(c);
  FUZZ_CHECK(vision::to_json(vision::border_config_from_json(j)) == j);
  return 0;
}
