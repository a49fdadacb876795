// The control config JSON file (control/control_config_json.hpp): what loads passes validate(),
// and to_json -> from_json gives the same config.
#include "clearbag/control/control_config_json.hpp"
#include "clearbag/core/errors.hpp"
#include "fuzz_util.hpp"

using namespace clearbag;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_file("control.json", data, size);
  control::ControlConfig c;
  try {
    c = control::read_control_config(path);
  } catch (const InputError&) {
    return 0;
  }
  c.validate();
  const nlohmann::json j = control::to_json(c);
  FUZZ_CHECK(control::to_json(control::control_config_from_json(j)) == j);
  return 0;
}
