// A sweep's records file on resume (trials/sweep.hpp read_trials: trials.jsonl, one record a
// line): every record read has a known failure mode and finite times, and to_json ->
// outcome_from_json gives the same record.
#include <cmath>

#include "clearbag/core/errors.hpp"
#include "clearbag/trials/sweep.hpp"
#include "fuzz_util.hpp"

using namespace clearbag;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_file("trials.jsonl", data, size);
  std::vector<trials::TrialOutcome> records;
  try {
    records = trials::read_trials(path);
  } catch (const InputError&) {
    return 0;
  }
  for (const trials::TrialOutcome& o : records) {
    FUZZ_CHECK(std::string(trials::to_string(o.failure)) != "unknown");
    FUZZ_CHECK(std::isfinite(o.decide_time_s) && std::isfinite(o.wall_time_s));
    if (o.grasp) FUZZ_CHECK(o.grasp->p_WG.allFinite() && std::isfinite(o.grasp->theta_rad));
    const nlohmann::json j = trials::to_json(o);
    FUZZ_CHECK(trials::to_json(trials::outcome_from_json(j)) == j);
    // and through the text of a line, as a resumed sweep reads it
    FUZZ_CHECK(trials::to_json(trials::outcome_from_json(nlohmann::json::parse(j.dump()))) == j);
  }
  return 0;
}
