// The records file of a sweep (trials.jsonl) read on resume: malformed lines and fields are
// InputErrors naming the file and line, never another exception.
#include <gtest/gtest.h>

#include <fstream>

#include "clearbag/core/errors.hpp"
#include "clearbag/trials/sweep.hpp"
#include "common/test_util.hpp"

using namespace clearbag;
using namespace clearbag::trials;

TEST(OutcomeRecord, MalformedLinesAndFieldsAreInputErrorsNamingTheFile) {
  const auto d = test::temp_dir("records_malformed");
  const std::string path = (d / "trials.jsonl").string();
  TrialOutcome o;
  o.spec = {"classical", Tips::kTape, Bag::kFlat, 3, Fidelity::kPinch};
  const std::string good = to_json(o).dump();
  auto message = [&](const std::string& text) {
    std::ofstream(path) << text;
    return test::input_error([&] { read_trials(path); });
  };
  // A number JSON cannot hold (nlohmann's out_of_range, not a parse_error) on a line before the
  // last.
  EXPECT_NE(message(R"({"seed": 1e999})"
                    "\n" +
                    good + "\n")
                .find("line 1"),
            std::string::npos);
  // ... and as the last line: an interrupted append, dropped.
  std::ofstream(path) << good << "\n"
                      << R"({"seed": 1e999})";
  EXPECT_EQ(read_trials(path).size(), 1u);
  nlohmann::json j = to_json(o);
  j["fidelity"] = 5;
  EXPECT_NE(message(j.dump() + "\n" + good + "\n").find("'fidelity'"), std::string::npos);
  j = to_json(o);
  j["seed"] = 1e300;
  EXPECT_NE(message(j.dump() + "\n" + good + "\n").find("'seed' must be an integer"),
            std::string::npos);
  j = to_json(o);
  j["wall_time_s"] = "long";
  EXPECT_NE(message(j.dump() + "\n" + good + "\n").find("'wall_time_s'"), std::string::npos);
}
