// A sweep's records file on resume (trials/sweep.hpp parse_trials, the parser read_trial_log runs
// on trials.jsonl: one record a line, a last line without its '\n' a torn append). What parses:
// the whole lines and the torn tail make up the text, the tail holds no '\n', there is one record
// per non-blank whole line; every record has a known failure mode and finite times, and to_json ->
// outcome_from_json gives the same record; the whole lines alone, and the records written back as
// lines, parse to the same records with no torn tail.
#include <algorithm>
#include <cmath>
#include <string_view>

#include "clearbag/core/errors.hpp"
#include "clearbag/trials/sweep.hpp"
#include "fuzz_util.hpp"

using namespace clearbag;

namespace {
std::vector<nlohmann::json> as_json(const std::vector<trials::TrialOutcome>& outcomes) {
  std::vector<nlohmann::json> out;
  for (const trials::TrialOutcome& o : outcomes) out.push_back(trials::to_json(o));
  return out;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  trials::TrialLog log;
  try {
    log = trials::parse_trials(text, "trials.jsonl");
  } catch (const InputError&) {
    return 0;
  }
  FUZZ_CHECK(log.valid_bytes + log.torn_tail_bytes == size);
  FUZZ_CHECK(log.valid_bytes == 0 || text[log.valid_bytes - 1] == '\n');
  FUZZ_CHECK(text.substr(log.valid_bytes).find('\n') == std::string_view::npos);
  const std::string_view whole = text.substr(0, log.valid_bytes);
  const auto lines = static_cast<std::size_t>(std::count(whole.begin(), whole.end(), '\n'));
  std::size_t blank = 0;
  for (std::size_t pos = 0; pos < whole.size(); pos = whole.find('\n', pos) + 1)
    blank += whole[pos] == '\n';
  FUZZ_CHECK(log.outcomes.size() == lines - blank);

  const std::vector<nlohmann::json> records = as_json(log.outcomes);
  std::string written;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const trials::TrialOutcome& o = log.outcomes[i];
    FUZZ_CHECK(std::string(trials::to_string(o.failure)) != "unknown");
    FUZZ_CHECK(std::isfinite(o.decide_time_s) && std::isfinite(o.wall_time_s));
    if (o.grasp) FUZZ_CHECK(o.grasp->p_WG.allFinite() && std::isfinite(o.grasp->theta_rad));
    FUZZ_CHECK(trials::to_json(trials::outcome_from_json(records[i])) == records[i]);
    written += records[i].dump() + "\n";
  }
  const trials::TrialLog cut = trials::parse_trials(whole, "trials.jsonl (whole lines)");
  FUZZ_CHECK(cut.torn_tail_bytes == 0 && cut.valid_bytes == whole.size());
  FUZZ_CHECK(as_json(cut.outcomes) == records);
  const trials::TrialLog rewritten = trials::parse_trials(written, "trials.jsonl (rewritten)");
  FUZZ_CHECK(rewritten.torn_tail_bytes == 0 && as_json(rewritten.outcomes) == records);
  return 0;
}
