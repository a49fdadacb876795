#include "clearbag/learn/evaluate.hpp"

#include <algorithm>
#include <sstream>

#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"
#include "model_impl.hpp"

namespace clearbag::learn {

Predictions predict_set(GraspModel& model, const LabelledSet& set) {
  Predictions out;
  for (std::size_t a = 0; a < set.frames.size(); a += 64) {
    const std::size_t b = std::min(set.frames.size(), a + 64);
    auto part =
        model.predict_batch(std::vector<NetFrame>(set.frames.begin() + a, set.frames.begin() + b));
    for (auto& p : part) out.push_back(std::move(p));
  }
  return out;
}

Predictions predict_constant(const GraspLabel& mean, std::size_t n) {
  GraspProposal p;
  p.uv_px = {mean.u_px, mean.v_px};
  p.theta_image_rad = wrap_half_turn(deg_to_rad(mean.theta_deg));
  p.score = 1.0;
  return Predictions(n, std::vector<GraspProposal>{p});
}

Predictions predict_planner(GraspPlanner& planner, const LabelledSet& set) {
  Predictions out;
  for (const NetFrame& f : set.frames) {
    RgbdFrame frame;
    frame.color_bgr = f.color_bgr;
    frame.depth_m = f.depth_m;
    out.push_back(planner.plan(frame).proposals);
  }
  return out;
}

LearnConfig DecodeVariant::apply(LearnConfig c) const {
  c.heatmap_sigma_px = heatmap_sigma_px;
  c.snap_to_edge_px = snap_to_edge_px;
  c.peak_min_distance_px = peak_min_distance_px;
  c.angle_source = angle_source;
  c.test_time_flips = test_time_flips;
  c.rank = rank;
  c.hedge_temperature = hedge_temperature;
  c.hedge_confidence = hedge_confidence;
  c.hedge_shrink = hedge_shrink;
  return c;
}

std::string format_px(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::vector<DecodeVariant> decode_variants(const std::vector<double>& sigmas_px,
                                           const std::vector<double>& snap_radii_px, int ensemble,
                                           bool hedges) {
  std::vector<DecodeVariant> v;
  for (int e : ensemble > 1 ? std::vector<int>{1, ensemble} : std::vector<int>{1})
    for (double sigma : sigmas_px)
      for (double snap : snap_radii_px.empty() ? std::vector<double>{0.0} : snap_radii_px)
        for (bool flips : {false, true})
          for (AngleSource a : {AngleSource::kNet, AngleSource::kEdge})
            for (double r : {3.0, 6.0, 10.0, 0.0}) {  // 0: the coverage ranking
              DecodeVariant d;
              d.heatmap_sigma_px = sigma;
              d.snap_to_edge_px = snap;
              d.peak_min_distance_px = r > 0 ? r : 3.0;
              d.rank = r > 0 ? PeakRanking::kHitMass : PeakRanking::kCoverage;
              d.angle_source = a;
              d.test_time_flips = flips;
              d.ensemble = e;
              d.name = (e > 1 ? "e" + std::to_string(e) + "_" : std::string()) +
                       (sigmas_px.size() > 1 ? "s" + format_px(sigma) + "_" : std::string()) +
                       (r > 0 ? "nms" + std::to_string(int(r)) : std::string("cov")) + "_" +
                       angle_source_name(a) + (flips ? "_flips" : "") +
                       (snap > 0 ? "_snap" + format_px(snap) : "");
              v.push_back(d);
            }
  if (hedges)
    for (double sigma : sigmas_px)
      for (const DecodeVariant& d : hedge_variants(sigma, sigmas_px.size() > 1)) v.push_back(d);
  return v;
}

std::vector<double> hedge_temperatures() { return {0.5, 1.0, 2.0, 4.0}; }
std::vector<double> hedge_confidences() { return {0.1, 0.2, 0.3, 0.4, 2.0}; }

std::vector<DecodeVariant> hedge_variants(double sigma_px, bool sigma_in_name) {
  // Every hedged variant is the default decoding (coverage ranking, edge angle) plus a hedge.
  auto hedged = [&](bool flips, double t, double c) {
    DecodeVariant d;
    d.heatmap_sigma_px = sigma_px;
    d.rank = PeakRanking::kCoverage;
    d.angle_source = AngleSource::kEdge;
    d.test_time_flips = flips;
    d.hedge_temperature = t;
    d.hedge_confidence = c;
    d.name = (sigma_in_name ? "s" + format_px(sigma_px) + "_" : std::string()) + "cov_edge" +
             (flips ? "_flips" : "") + "_hT" + format_px(t) + "_c" +
             (c > 1 ? std::string("All") : format_px(c));
    return d;
  };
  std::vector<DecodeVariant> v;
  for (bool flips : {true, false})
    for (double t : hedge_temperatures())
      for (double c : hedge_confidences()) v.push_back(hedged(flips, t, c));
  for (bool flips : {true, false})
    for (double t : {1.0, 2.0})
      for (double shrink : {0.25, 0.5}) {
        DecodeVariant d = hedged(flips, t, 2.0);
        d.hedge_shrink = shrink;
        d.name += "_shrink" + format_px(shrink);
        v.push_back(d);
      }
  return v;
}

double selection_score(const Metrics& m) { return m.hit_rate + m.top3_hit_rate.value_or(0.0); }

namespace {
std::string list_string(const std::vector<int>& v) {
  std::ostringstream s;
  for (std::size_t i = 0; i < v.size(); ++i) s << (i ? "," : "") << v[i];
  return s.str();
}
void append(Predictions& all, const Predictions& part) {
  all.insert(all.end(), part.begin(), part.end());
}
}  // namespace

std::vector<DeployBudget> deploy_budgets() {
  return {{"deployable", 1, true}, {"one_pass", 1, false}, {"two_nets", 2, true}};
}

CrossValidationResult cross_validate(const std::vector<Session>& sessions, int k,
                                     const LearnConfig& base, const PlannerFactory& classical,
                                     const std::function<void(const std::string&)>& log,
                                     const CrossValidationSearch& search) {
  const std::vector<double>& heatmap_sigmas_px = search.heatmap_sigmas_px;
  const int n = int(sessions.size());
  if (n < 3)
    throw InputError("cross-validation needs at least 3 sessions, got " + std::to_string(n));
  if (k < 2 || k > n)
    throw InputError("--cross-validate K must be in [2, " + std::to_string(n) + "], got " +
                     std::to_string(k));
  base.validate();
  CrossValidationResult result;
  Predictions all_paper, all_heat, all_heat_ed, all_heat_med, all_mean, all_classical, all_sel,
      all_sel_dep, all_sel_mean_px;
  const std::vector<double> sigmas =
      heatmap_sigmas_px.empty() ? std::vector<double>{base.heatmap_sigma_px} : heatmap_sigmas_px;
  for (double sg : sigmas) {
    LearnConfig c = base;
    c.heatmap_sigma_px = sg;
    c.validate();
  }
  if (search.ensemble < 1 || search.ensemble > 16)
    throw InputError("ensemble size must be in [1, 16], got " + std::to_string(search.ensemble));
  result.variants = decode_variants(sigmas, search.snap_radii_px, search.ensemble, search.hedges);
  result.budgets = deploy_budgets();
  std::vector<Predictions> all_sel_budget(result.budgets.size());
  for (const auto& d : result.variants) d.apply(base).validate();
  std::vector<Predictions> all_variant(result.variants.size());
  std::vector<GraspLabel> all_labels;
  std::unique_ptr<GraspPlanner> classical_planner = classical ? classical() : nullptr;
  result.has_classical = classical_planner != nullptr;
  for (int f = 0; f < k; ++f) {
    const int a = f * n / k, b = (f + 1) * n / k;  // fold = sessions [a, b)
    const int val_index = b % n;                   // the session after the fold, cyclically
    std::vector<Session> test, val, train;
    CrossValidationResult::Fold fold;
    for (int i = 0; i < n; ++i) {
      if (i >= a && i < b) {
        test.push_back(sessions[i]);
        fold.test_sessions.push_back(sessions[i].index);
      } else if (i == val_index) {
        val.push_back(sessions[i]);
        fold.val_sessions.push_back(sessions[i].index);
      } else {
        train.push_back(sessions[i]);
        fold.train_sessions.push_back(sessions[i].index);
      }
    }
    const LabelledSet train_set = make_labelled_set(train), val_set = make_labelled_set(val),
                      test_set = make_labelled_set(test);
    if (log)
      log("fold " + std::to_string(f + 1) + "/" + std::to_string(k) + ": test sessions " +
          list_string(fold.test_sessions) + ", validation " + list_string(fold.val_sessions) +
          ", training " + list_string(fold.train_sessions));
    Predictions by_arch[2], heat_ed, heat_med;
    auto log_epoch = [&](const TrainResult& t, const std::string& what) {
      if (log)
        log("  " + what + ": best epoch " + std::to_string(t.model.info().best_epoch) + " of " +
            std::to_string(t.model.info().epochs));
    };
    {
      LearnConfig c = base;
      c.architecture = Architecture::kPaper;
      auto trained = train_model(train_set, val_set, c);
      by_arch[0] = predict_set(trained.model, test_set);
      log_epoch(trained, "paper");
    }
    // One heatmap net per label sigma; the first gives the plain rows. Decode variants are scored
    // on the validation session (to pick one) and on the test fold.
    std::vector<Predictions> var_test(result.variants.size());
    for (std::size_t si = 0; si < sigmas.size(); ++si) {
      LearnConfig c = base;
      c.architecture = Architecture::kHeatmap;
      c.heatmap_sigma_px = sigmas[si];
      auto trained = train_model(train_set, val_set, c);
      // The ensemble: this net and search.ensemble - 1 more, trained with the next seeds; it
      // shares their weights (the single net stays usable on its own).
      GraspModel ensemble(trained.model.info());
      ensemble.impl().net = trained.model.impl().net;
      for (int e = 1; e < search.ensemble; ++e) {
        LearnConfig ce = c;
        ce.seed = c.seed + unsigned(e);
        auto more = train_model(train_set, val_set, ce);
        ensemble.impl().members.push_back(more.model.impl().net);
        log_epoch(more, "heatmap (sigma " + format_px(sigmas[si]) + ", seed " +
                            std::to_string(ce.seed) + ")");
      }
      if (si == 0) {
        by_arch[1] = predict_set(trained.model, test_set);
        trained.model.mutable_info().config.rank = PeakRanking::kExpectedDistance;
        heat_ed = predict_set(trained.model, test_set);
        trained.model.mutable_info().config.rank = PeakRanking::kMedian;
        heat_med = predict_set(trained.model, test_set);
      }
      for (std::size_t v = 0; v < result.variants.size(); ++v) {
        const DecodeVariant& d = result.variants[v];
        if (d.heatmap_sigma_px != sigmas[si]) continue;
        GraspModel& model = d.ensemble > 1 ? ensemble : trained.model;
        model.mutable_info().config = d.apply(c);
        const auto pv = predict_set(model, val_set);
        var_test[v] = predict_set(model, test_set);
        fold.variant_val.resize(result.variants.size());
        fold.variant_test.resize(result.variants.size());
        fold.variant_val[v] = compute_metrics(pv, val_set.labels, true);
        fold.variant_test[v] = compute_metrics(var_test[v], test_set.labels, true);
      }
      log_epoch(trained, "heatmap (sigma " + format_px(sigmas[si]) + ")");
    }
    fold.selected_deployable = -1;
    fold.selected_mean_px = -1;
    fold.selected_budget.assign(result.budgets.size(), -1);
    for (std::size_t v = 0; v < result.variants.size(); ++v) {
      append(all_variant[v], var_test[v]);
      if (result.variants[v].deployable() &&
          (fold.selected_mean_px < 0 ||
           fold.variant_val[v].mean_px < fold.variant_val[fold.selected_mean_px].mean_px))
        fold.selected_mean_px = int(v);
      // The hit-based picks are among the unhedged decodings only.
      if (result.variants[v].hedged()) continue;
      const double score = selection_score(fold.variant_val[v]);
      if (score > selection_score(fold.variant_val[fold.selected])) fold.selected = int(v);
      if (result.variants[v].deployable() &&
          (fold.selected_deployable < 0 ||
           score > selection_score(fold.variant_val[fold.selected_deployable])))
        fold.selected_deployable = int(v);
      for (std::size_t b = 0; b < result.budgets.size(); ++b) {
        int& pick = fold.selected_budget[b];
        if (result.budgets[b].admits(result.variants[v]) &&
            (pick < 0 || score > selection_score(fold.variant_val[pick])))
          pick = int(v);
      }
    }
    append(all_sel, var_test[fold.selected]);
    append(all_sel_dep, var_test[fold.selected_deployable]);
    append(all_sel_mean_px, var_test[fold.selected_mean_px]);
    for (std::size_t b = 0; b < result.budgets.size(); ++b)
      append(all_sel_budget[b], var_test[fold.selected_budget[b]]);
    if (log)
      log("  picked on the validation session: " + result.variants[fold.selected].name +
          " (deployable: " + result.variants[fold.selected_deployable].name +
          "; least mean px: " + result.variants[fold.selected_mean_px].name + ")");
    const auto mean_pred = predict_constant(mean_label(train_set.labels), test_set.frames.size());
    fold.paper = compute_metrics(by_arch[0], test_set.labels, false);
    fold.heatmap = compute_metrics(by_arch[1], test_set.labels, true);
    fold.heatmap_expected_distance = compute_metrics(heat_ed, test_set.labels, true);
    fold.heatmap_median = compute_metrics(heat_med, test_set.labels, true);
    fold.mean = compute_metrics(mean_pred, test_set.labels, false);
    append(all_paper, by_arch[0]);
    append(all_heat, by_arch[1]);
    append(all_heat_ed, heat_ed);
    append(all_heat_med, heat_med);
    append(all_mean, mean_pred);
    if (classical_planner) {
      const auto cp = predict_planner(*classical_planner, test_set);
      fold.classical = compute_metrics(cp, test_set.labels, true);
      fold.has_classical = true;
      append(all_classical, cp);
    }
    all_labels.insert(all_labels.end(), test_set.labels.begin(), test_set.labels.end());
    result.folds.push_back(fold);
  }
  result.paper = compute_metrics(all_paper, all_labels, false);
  result.heatmap = compute_metrics(all_heat, all_labels, true);
  result.heatmap_expected_distance = compute_metrics(all_heat_ed, all_labels, true);
  result.heatmap_median = compute_metrics(all_heat_med, all_labels, true);
  result.mean = compute_metrics(all_mean, all_labels, false);
  result.heatmap_selected = compute_metrics(all_sel, all_labels, true);
  result.heatmap_selected_deployable = compute_metrics(all_sel_dep, all_labels, true);
  result.heatmap_selected_mean_px = compute_metrics(all_sel_mean_px, all_labels, true);
  for (const auto& p : all_sel_budget)
    result.heatmap_selected_budget.push_back(compute_metrics(p, all_labels, true));
  for (const auto& p : all_variant)
    result.variant_pooled.push_back(compute_metrics(p, all_labels, true));
  if (result.has_classical) result.classical = compute_metrics(all_classical, all_labels, true);
  return result;
}

}  // namespace clearbag::learn
