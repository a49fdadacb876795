#include "clearbag/trials/observations.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "clearbag/core/errors.hpp"

namespace clearbag::trials {

namespace {

std::optional<int> optional_count(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || j.at(key).is_null()) return std::nullopt;
  return j.at(key).get<int>();
}

void check_cell(const ObservedCell& c, const std::string& where) {
  auto bad = [&](const std::string& what) { throw InputError(where + ": " + what); };
  if (c.planner.empty() || c.tips.empty() || c.bag.empty())
    bad("planner, tips and bag are required");
  if (c.trials < 1) bad("trials: expected >= 1, got " + std::to_string(c.trials));
  if (c.successes < 0 || c.successes > c.trials)
    bad("successes: expected 0.." + std::to_string(c.trials) + ", got " +
        std::to_string(c.successes));
  if (c.good_choices && (*c.good_choices < 0 || *c.good_choices > c.trials))
    bad("good_choices: expected 0.." + std::to_string(c.trials));
  if (c.slipped_lifting && (*c.slipped_lifting < 0 || *c.slipped_lifting > c.trials - c.successes))
    bad("slipped_lifting: expected 0.." + std::to_string(c.trials - c.successes) +
        " (the failures)");
}

}  // namespace

std::vector<ObservedCell> load_observations(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("observations file " + path + ": cannot be read");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError("observations file " + path + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("cells") || !j.at("cells").is_array() || j.at("cells").empty())
    throw InputError("observations file " + path +
                     ": expected an object with a non-empty 'cells' array");
  std::vector<ObservedCell> cells;
  for (std::size_t i = 0; i < j.at("cells").size(); ++i) {
    const auto& jc = j.at("cells").at(i);
    const std::string where = "observations file " + path + ", cells[" + std::to_string(i) + "]";
    ObservedCell c;
    try {
      c.planner = jc.at("planner").get<std::string>();
      c.tips = jc.at("tips").get<std::string>();
      c.bag = jc.at("bag").get<std::string>();
      c.trials = jc.at("trials").get<int>();
      c.successes = jc.at("successes").get<int>();
      c.good_choices = optional_count(jc, "good_choices");
      c.slipped_lifting = optional_count(jc, "slipped_lifting");
      c.source = jc.value("source", std::string());
    } catch (const nlohmann::json::exception& e) {
      throw InputError(where + ": " + e.what());
    }
    check_cell(c, where);
    cells.push_back(std::move(c));
  }
  return cells;
}

double binomial_log_pmf(int k, int n, double p) {
  if (n < 0 || k < 0 || k > n || !(p >= 0.0 && p <= 1.0))
    throw InputError("binomial_log_pmf: expected 0 <= k <= n and p in [0, 1]");
  const double ninf = -std::numeric_limits<double>::infinity();
  if (p == 0.0) return k == 0 ? 0.0 : ninf;
  if (p == 1.0) return k == n ? 0.0 : ninf;
  return std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) + k * std::log(p) +
         (n - k) * std::log1p(-p);
}

double jeffreys_rate(int k, int n) {
  if (n < 0 || k < 0 || k > n) throw InputError("jeffreys_rate: expected 0 <= k <= n");
  return (k + 0.5) / (n + 1.0);
}

double exact_joint_p_value(const std::vector<BinomialTerm>& terms) {
  double outcomes = 1.0;
  for (const auto& t : terms) {
    if (t.trials < 0 || t.observed < 0 || t.observed > t.trials || !(t.p >= 0.0 && t.p <= 1.0))
      throw InputError("exact_joint_p_value: expected 0 <= observed <= trials and p in [0, 1]");
    outcomes *= t.trials + 1.0;
  }
  if (outcomes > 1e7)
    throw InputError("exact_joint_p_value: more than 10^7 joint outcomes to enumerate");
  // Per term, the log-probability of every count; then a walk over all joint outcomes.
  std::vector<std::vector<double>> logp(terms.size());
  double observed = 0.0;
  for (std::size_t i = 0; i < terms.size(); ++i) {
    for (int k = 0; k <= terms[i].trials; ++k)
      logp[i].push_back(binomial_log_pmf(k, terms[i].trials, terms[i].p));
    observed += logp[i][terms[i].observed];
  }
  // Outcomes tied with the observed one (to rounding) count as "at most as likely".
  const double threshold = observed + 1e-9 * std::max(1.0, std::abs(observed));
  std::vector<int> x(terms.size(), 0);
  double p_value = 0.0;
  while (true) {
    double l = 0.0;
    for (std::size_t i = 0; i < terms.size(); ++i) l += logp[i][x[i]];
    if (l <= threshold) p_value += std::exp(l);
    std::size_t i = 0;
    for (; i < terms.size(); ++i) {
      if (++x[i] <= terms[i].trials) break;
      x[i] = 0;
    }
    if (i == terms.size()) break;
  }
  return std::min(1.0, p_value);
}

double fisher_exact_two_sided(int a, int b, int c, int d) {
  if (a < 0 || b < 0 || c < 0 || d < 0)
    throw InputError("fisher_exact_two_sided: counts must be >= 0");
  const int row1 = a + b, row2 = c + d, col1 = a + c, n = a + b + c + d;
  // Hypergeometric log-probability of a table with x in the top-left cell, margins fixed.
  auto log_h = [&](int x) {
    auto lc = [](int m, int k) {
      return std::lgamma(m + 1.0) - std::lgamma(k + 1.0) - std::lgamma(m - k + 1.0);
    };
    return lc(row1, x) + lc(row2, col1 - x) - lc(n, col1);
  };
  const double observed = log_h(a);
  const double threshold = observed + 1e-9 * std::max(1.0, std::abs(observed));
  double p = 0.0;
  for (int x = std::max(0, col1 - row2); x <= std::min(row1, col1); ++x)
    if (log_h(x) <= threshold) p += std::exp(log_h(x));
  return std::min(1.0, p);
}

Judgement judge(const std::vector<CellSummary>& sim, const std::vector<ObservedCell>& real) {
  Judgement out;
  std::vector<BinomialTerm> terms;
  for (const auto& r : real) {
    const CellSummary* s = nullptr;
    for (const auto& c : sim)
      if (c.planner == r.planner && c.tips == r.tips && c.bag == r.bag && c.trials > 0) s = &c;
    if (!s) {
      out.unmatched.push_back(r);
      continue;
    }
    CellJudgement cj;
    cj.real = r;
    cj.sim_trials = s->trials;
    cj.sim_successes = s->successes;
    cj.p_sim = jeffreys_rate(s->successes, s->trials);
    const BinomialTerm success{r.successes, r.trials, cj.p_sim};
    cj.p_value = exact_joint_p_value({success});
    terms.push_back(success);
    const int real_failures = r.trials - r.successes;
    if (r.slipped_lifting && real_failures > 0) {
      const auto it = s->failure_modes.find(to_string(FailureMode::kSlippedWhileLifting));
      const int slips = it == s->failure_modes.end() ? 0 : it->second;
      const BinomialTerm slip{*r.slipped_lifting, real_failures,
                              jeffreys_rate(slips, s->trials - s->successes)};
      cj.slip_share_sim = slip.p;
      cj.slip_p_value = exact_joint_p_value({slip});
      terms.push_back(slip);
    }
    out.cells.push_back(std::move(cj));
  }
  out.joint_p_value = terms.empty() ? 1.0 : exact_joint_p_value(terms);
  return out;
}

nlohmann::json to_json(const Judgement& j) {
  nlohmann::json cells = nlohmann::json::array();
  for (const auto& c : j.cells) {
    nlohmann::json e = {{"planner", c.real.planner},
                        {"tips", c.real.tips},
                        {"bag", c.real.bag},
                        {"real_trials", c.real.trials},
                        {"real_successes", c.real.successes},
                        {"sim_trials", c.sim_trials},
                        {"sim_successes", c.sim_successes},
                        {"p_sim", c.p_sim},
                        {"p_value", c.p_value}};
    if (c.slip_share_sim) {
      e["real_slipped_lifting"] = *c.real.slipped_lifting;
      e["slip_share_sim"] = *c.slip_share_sim;
      e["slip_p_value"] = *c.slip_p_value;
    }
    cells.push_back(e);
  }
  nlohmann::json unmatched = nlohmann::json::array();
  for (const auto& r : j.unmatched) unmatched.push_back(r.planner + "/" + r.tips + "/" + r.bag);
  return {{"cells", cells},
          {"unmatched", unmatched},
          {"joint_p_value", j.joint_p_value},
          {"rejected_at_5pct", j.rejected()}};
}

}  // namespace clearbag::trials
