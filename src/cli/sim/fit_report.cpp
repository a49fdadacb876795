// fit.json and fit.md of `clearbag lab fit`.
#include "sim/fit_report.hpp"

#include <iomanip>
#include <sstream>

namespace clearbag::cli {

namespace {

using trials::cell_key;

std::string fixed(double v, int digits) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << v;
  return os.str();
}

std::string general(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

const trials::CellSummary* find_cell(const std::vector<trials::CellSummary>& cells,
                                     const std::string& key) {
  for (const auto& c : cells)
    if (cell_key(c.planner, c.tips, c.bag) == key) return &c;
  return nullptr;
}

int slips(const trials::CellSummary& c) {
  const auto it = c.failure_modes.find(to_string(trials::FailureMode::kSlippedWhileLifting));
  return it == c.failure_modes.end() ? 0 : it->second;
}

std::string values_text(const std::vector<FitAxis>& axes, const FitPointSpec& p) {
  std::string s;
  for (std::size_t i = 0; i < axes.size(); ++i)
    s += (i ? ", " : "") + axes[i].name + " " + general(p.values[i]);
  return s;
}

/// "k/n" of a cell, "k/n (u unstable)" where some trials went unstable.
std::string count_text(const trials::CellSummary* c) {
  if (!c) return "-";
  std::string s = std::to_string(c->successes) + "/" + std::to_string(c->trials);
  if (c->unstable) s += " (" + std::to_string(c->unstable) + " unstable)";
  return s;
}

}  // namespace

Landings landings(const std::vector<FitPointTrials>& points) {
  Landings out;
  if (points.empty()) return out;
  std::map<std::string, std::string> first;  // trial key -> landed_on at the first point
  for (const auto& o : points.front().outcomes) {
    ++out.by_cell[cell_key(o.spec.planner, trials::to_string(o.spec.tips),
                           trials::to_string(o.spec.bag))]
                 [o.landed_on.empty() ? "none" : o.landed_on];
    first[o.spec.key()] = o.landed_on;
  }
  for (std::size_t i = 1; i < points.size(); ++i)
    for (const auto& o : points[i].outcomes) {
      const auto it = first.find(o.spec.key());
      if (it != first.end() && it->second != o.landed_on) out.same_at_every_point = false;
    }
  return out;
}

nlohmann::json fit_report_json(const std::vector<FitAxis>& axes,
                               const std::vector<FitPointTrials>& points,
                               const trials::GridFit& fit, const std::string& observations_path) {
  nlohmann::json j = trials::to_json(fit);
  nlohmann::json jaxes = nlohmann::json::array();
  for (const auto& a : axes) jaxes.push_back({{"name", a.name}, {"values", a.values}});
  j["axes"] = jaxes;
  j["observations"] = observations_path;
  for (std::size_t i = 0; i < points.size(); ++i) {
    auto& jp = j["points"][i];
    jp["folder"] = points[i].spec.folder;
    jp["values"] = points[i].spec.values;
    nlohmann::json cells = nlohmann::json::array();
    for (const auto& c : points[i].cells) cells.push_back(trials::to_json(c));
    jp["sim_cells"] = cells;
  }
  const auto l = landings(points);
  j["landings"] = l.by_cell;
  j["landings_same_at_every_point"] = l.same_at_every_point;
  return j;
}

std::string fit_report_markdown(const std::vector<FitAxis>& axes,
                                const std::vector<FitPointTrials>& points,
                                const trials::GridFit& fit,
                                const std::vector<trials::ObservedCell>& real,
                                const std::string& observations_path) {
  std::ostringstream md;
  md << "# Simulated trials fitted to the paper's trial counts\n\n";
  md << "Real counts: `" << observations_path << "`. A point is consistent when the exact joint "
     << "p-value of every fitted count is at least " << general(100 * fit.alpha)
     << " %; simulated rates are Jeffreys estimates (k + 1/2) / (n + 1) of the point's trials.\n\n";
  md << "Terms: each fitted cell's successes of its real trials";
  for (const auto& t : fit.points.front().terms)
    if (t.count == "slipped_lifting")
      md << "; " << t.cell << ": " << t.term.observed << " of its " << t.term.trials
         << " real failures slipped while lifting";
  md << ".\n";
  if (!fit.unfitted.empty()) {
    md << "Not fitted (no simulated trials at every point):";
    for (const auto& u : fit.unfitted) md << " " << u;
    md << ".\n";
  }
  md << "\n| point |";
  for (const auto& a : axes) md << " " << a.name << " |";
  for (const auto& c : fit.cells) md << " " << c << " |";
  md << " slipped lifting / failures |";
  md << " log L | p | consistent |\n|---|";
  for (std::size_t i = 0; i < axes.size() + fit.cells.size(); ++i) md << "---|";
  md << "---|---|---|---|\n";
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& pf = fit.points[i];
    md << "| " << i << (i == fit.best ? " (best)" : "") << " |";
    for (double v : points[i].spec.values) md << " " << general(v) << " |";
    for (const auto& c : fit.cells) {
      md << " " << count_text(find_cell(points[i].cells, c)) << " |";
    }
    md << " ";
    bool any = false;
    for (const auto& t : pf.terms)
      if (t.count == "slipped_lifting") {
        const auto* s = find_cell(points[i].cells, t.cell);
        md << (any ? "; " : "") << slips(*s) << "/" << (s->trials - s->successes);
        any = true;
      }
    md << (any ? "" : "-") << " | " << fixed(pf.log_likelihood, 2) << " | " << fixed(pf.p_value, 4)
       << " | " << (pf.consistent ? "yes" : "no") << " |\n";
  }
  md << "\nPaper: ";
  for (std::size_t k = 0; k < fit.cells.size(); ++k)
    for (const auto& r : real)
      if (cell_key(r.planner, r.tips, r.bag) == fit.cells[k])
        md << (k ? ", " : "") << fit.cells[k] << " " << r.successes << "/" << r.trials;
  md << ".\n\n";
  md << "**Best point**: " << fit.best << " (" << values_text(axes, points[fit.best].spec)
     << "), log L " << fixed(fit.points[fit.best].log_likelihood, 2) << ", p "
     << fixed(fit.points[fit.best].p_value, 4) << ".\n\n";
  md << "**Consistent region** (not rejected at " << general(100 * fit.alpha) << " %): ";
  if (fit.consistent.empty()) md << "none of the " << points.size() << " points";
  for (std::size_t k = 0; k < fit.consistent.size(); ++k)
    md << (k ? "; " : "") << fit.consistent[k] << " ("
       << values_text(axes, points[fit.consistent[k]].spec) << ")";
  md << ".\n";
  if (!fit.hold_out.empty()) {
    md << "\n## Leave one cell out\n\nThe best point of the other cells' terms predicts the "
          "held-out"
       << " cell: its simulated rate, the rate's Wilson 95 % interval, the central 95 % range of"
       << " counts out of the real trials at that rate, the real count and its exact p-value.\n\n";
    md << "| held-out cell | best point without it | sim | p_sim | Wilson 95 % | predicted "
          "count (95 %) | real | p | inside |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& h : fit.hold_out)
      md << "| " << cell_key(h.real.planner, h.real.tips, h.real.bag) << " | " << h.best_point
         << " | " << h.sim_successes << "/" << h.sim_trials << " | " << fixed(h.p_predicted, 3)
         << " | " << fixed(h.sim_ci.low, 2) << "-" << fixed(h.sim_ci.high, 2) << " | "
         << h.range.low << "-" << h.range.high << " of " << h.real.trials << " | "
         << h.real.successes << "/" << h.real.trials << " | " << fixed(h.p_value, 4) << " | "
         << (h.inside ? "yes" : "no") << " |\n";
  }
  const auto l = landings(points);
  md << "\n## Where the grasps landed\n\nGround truth at the executed grasp (point 0's trials);"
     << " the paper's good-choice counts are the authors' judgement, not a spot label, so they"
     << " are beside the table, not in the likelihood.\n\n| cell | landed on | paper: good "
        "choices |\n|---|---|---|\n";
  for (const auto& [cell, counts] : l.by_cell) {
    md << "| " << cell << " | ";
    bool first = true;
    for (const auto& [spot, n] : counts)
      md << (first ? "" : ", ") << spot << " " << n, first = false;
    md << " | ";
    std::string good = "-";
    for (const auto& r : real)
      if (cell_key(r.planner, r.tips, r.bag) == cell && r.good_choices)
        good = std::to_string(*r.good_choices) + "/" + std::to_string(r.trials);
    md << good << " |\n";
  }
  md << "\nLandings the same at every grid point (trial by trial): "
     << (l.same_at_every_point ? "yes" : "no") << ".\n";
  return md.str();
}

}  // namespace clearbag::cli
