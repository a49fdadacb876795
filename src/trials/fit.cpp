#include "clearbag/trials/fit.hpp"

#include <algorithm>
#include <cmath>

#include "clearbag/core/errors.hpp"

namespace clearbag::trials {

namespace {

const CellSummary* find_sim(const std::vector<CellSummary>& sim, const std::string& key) {
  for (const auto& c : sim)
    if (cell_key(c.planner, c.tips, c.bag) == key && c.trials > 0) return &c;
  return nullptr;
}

const ObservedCell& find_real(const std::vector<ObservedCell>& real, const std::string& key) {
  for (const auto& r : real)
    if (cell_key(r.planner, r.tips, r.bag) == key) return r;
  throw InputError("fit: no real cell " + key);
}

std::vector<FitTerm> without_cell(const std::vector<FitTerm>& terms, const std::string& cell) {
  std::vector<FitTerm> out;
  for (const auto& t : terms)
    if (t.cell != cell) out.push_back(t);
  return out;
}

std::vector<BinomialTerm> binomials(const std::vector<FitTerm>& terms) {
  std::vector<BinomialTerm> out;
  for (const auto& t : terms) out.push_back(t.term);
  return out;
}

/// Index of the largest value, the first of equals (to rounding).
std::size_t argmax(const std::vector<double>& v) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i] > v[best] + 1e-12 * std::max(1.0, std::abs(v[best]))) best = i;
  return best;
}

}  // namespace

std::string cell_key(const std::string& planner, const std::string& tips, const std::string& bag) {
  return planner + "/" + tips + "/" + bag;
}

std::vector<FitTerm> fit_terms(const std::vector<CellSummary>& sim,
                               const std::vector<ObservedCell>& real,
                               const std::vector<std::string>& cells) {
  std::vector<FitTerm> terms;
  for (const auto& key : cells) {
    const ObservedCell& r = find_real(real, key);
    const CellSummary* s = find_sim(sim, key);
    if (!s) throw InputError("fit: no simulated trials for the cell " + key);
    terms.push_back(
        {key, "successes", {r.successes, r.trials, jeffreys_rate(s->successes, s->trials)}});
    const int real_failures = r.trials - r.successes;
    if (r.slipped_lifting && real_failures > 0) {
      const auto it = s->failure_modes.find(to_string(FailureMode::kSlippedWhileLifting));
      const int slips = it == s->failure_modes.end() ? 0 : it->second;
      terms.push_back(
          {key,
           "slipped_lifting",
           {*r.slipped_lifting, real_failures, jeffreys_rate(slips, s->trials - s->successes)}});
    }
  }
  return terms;
}

double joint_log_likelihood(const std::vector<FitTerm>& terms) {
  double l = 0.0;
  for (const auto& t : terms) l += binomial_log_pmf(t.term.observed, t.term.trials, t.term.p);
  return l;
}

CountRange binomial_central_range(int n, double p, double level) {
  if (n < 0 || !(p >= 0.0 && p <= 1.0) || !(level > 0.0 && level < 1.0))
    throw InputError("binomial_central_range: expected n >= 0, p in [0, 1], level in (0, 1)");
  const double tail = 0.5 * (1.0 - level);
  CountRange r{n, n};
  double cdf = 0.0;
  bool have_low = false;
  for (int k = 0; k <= n; ++k) {
    cdf += std::exp(binomial_log_pmf(k, n, p));
    if (!have_low && cdf > tail) r.low = k, have_low = true;
    if (cdf >= 1.0 - tail - 1e-12) {
      r.high = k;
      break;
    }
  }
  return r;
}

GridFit fit_grid(const std::vector<std::vector<CellSummary>>& sim,
                 const std::vector<ObservedCell>& real, double alpha) {
  if (sim.empty()) throw InputError("fit: the grid has no points");
  GridFit fit;
  fit.alpha = alpha;
  for (const auto& r : real) {
    const auto key = cell_key(r.planner, r.tips, r.bag);
    const bool everywhere = std::all_of(
        sim.begin(), sim.end(), [&](const auto& cells) { return find_sim(cells, key) != nullptr; });
    (everywhere ? fit.cells : fit.unfitted).push_back(key);
  }
  if (fit.cells.empty())
    throw InputError("fit: no real cell has simulated trials at every grid point");

  std::vector<double> log_l;
  for (const auto& cells : sim) {
    PointFit p;
    p.terms = fit_terms(cells, real, fit.cells);
    p.log_likelihood = joint_log_likelihood(p.terms);
    p.p_value = exact_joint_p_value(binomials(p.terms));
    p.consistent = p.p_value >= alpha;
    log_l.push_back(p.log_likelihood);
    fit.points.push_back(std::move(p));
  }
  fit.best = argmax(log_l);
  for (std::size_t i = 0; i < fit.points.size(); ++i)
    if (fit.points[i].consistent) fit.consistent.push_back(i);

  if (fit.cells.size() < 2) return fit;
  for (const auto& held : fit.cells) {
    std::vector<double> rest;
    for (const auto& p : fit.points)
      rest.push_back(joint_log_likelihood(without_cell(p.terms, held)));
    HoldOut h;
    h.real = find_real(real, held);
    h.best_point = argmax(rest);
    const CellSummary& s = *find_sim(sim[h.best_point], held);
    h.sim_trials = s.trials;
    h.sim_successes = s.successes;
    h.p_predicted = jeffreys_rate(s.successes, s.trials);
    h.sim_ci = wilson_interval(s.successes, s.trials);
    h.range = binomial_central_range(h.real.trials, h.p_predicted);
    h.p_value = exact_joint_p_value({{h.real.successes, h.real.trials, h.p_predicted}});
    h.inside = h.real.successes >= h.range.low && h.real.successes <= h.range.high;
    fit.hold_out.push_back(std::move(h));
  }
  return fit;
}

nlohmann::json to_json(const GridFit& fit) {
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : fit.points) {
    nlohmann::json terms = nlohmann::json::array();
    for (const auto& t : p.terms)
      terms.push_back({{"cell", t.cell},
                       {"count", t.count},
                       {"observed", t.term.observed},
                       {"of", t.term.trials},
                       {"p_sim", t.term.p}});
    points.push_back({{"log_likelihood", p.log_likelihood},
                      {"p_value", p.p_value},
                      {"consistent", p.consistent},
                      {"terms", terms}});
  }
  nlohmann::json hold = nlohmann::json::array();
  for (const auto& h : fit.hold_out)
    hold.push_back({{"cell", cell_key(h.real.planner, h.real.tips, h.real.bag)},
                    {"best_point_without_it", h.best_point},
                    {"sim_trials", h.sim_trials},
                    {"sim_successes", h.sim_successes},
                    {"p_predicted", h.p_predicted},
                    {"sim_ci_low", h.sim_ci.low},
                    {"sim_ci_high", h.sim_ci.high},
                    {"predicted_count_low", h.range.low},
                    {"predicted_count_high", h.range.high},
                    {"real_trials", h.real.trials},
                    {"real_successes", h.real.successes},
                    {"p_value", h.p_value},
                    {"inside", h.inside}});
  return {{"alpha", fit.alpha}, {"cells", fit.cells}, {"unfitted", fit.unfitted},
          {"points", points},   {"best", fit.best},   {"consistent", fit.consistent},
          {"hold_out", hold}};
}

}  // namespace clearbag::trials
