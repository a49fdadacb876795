#include "clearbag/learn/evaluate.hpp"

#include <algorithm>
#include <sstream>

#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"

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
  c.peak_min_distance_px = peak_min_distance_px;
  c.angle_source = angle_source;
  c.test_time_flips = test_time_flips;
  return c;
}

std::vector<DecodeVariant> decode_variants() {
  std::vector<DecodeVariant> v;
  for (bool flips : {false, true})
    for (AngleSource a : {AngleSource::kNet, AngleSource::kEdge})
      for (double r : {3.0, 6.0, 10.0}) {
        DecodeVariant d;
        d.peak_min_distance_px = r;
        d.angle_source = a;
        d.test_time_flips = flips;
        d.name = "nms" + std::to_string(int(r)) + "_" + angle_source_name(a) +
                 (flips ? "_flips" : "");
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

CrossValidationResult cross_validate(const std::vector<Session>& sessions, int k,
                                     const LearnConfig& base, const PlannerFactory& classical,
                                     const std::function<void(const std::string&)>& log) {
  const int n = int(sessions.size());
  if (n < 3)
    throw InputError("cross-validation needs at least 3 sessions, got " + std::to_string(n));
  if (k < 2 || k > n)
    throw InputError("--cross-validate K must be in [2, " + std::to_string(n) + "], got " +
                     std::to_string(k));
  base.validate();
  CrossValidationResult result;
  Predictions all_paper, all_heat, all_heat_ed, all_heat_med, all_mean, all_classical, all_sel;
  result.variants = decode_variants();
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
    for (Architecture arch : {Architecture::kPaper, Architecture::kHeatmap}) {
      LearnConfig c = base;
      c.architecture = arch;
      auto trained = train_model(train_set, val_set, c);
      const auto pred = predict_set(trained.model, test_set);
      by_arch[arch == Architecture::kPaper ? 0 : 1] = pred;
      if (arch == Architecture::kHeatmap) {
        trained.model.mutable_info().config.rank = PeakRanking::kExpectedDistance;
        heat_ed = predict_set(trained.model, test_set);
        trained.model.mutable_info().config.rank = PeakRanking::kMedian;
        heat_med = predict_set(trained.model, test_set);
        // Decode variants, scored on the validation session (to pick one) and the test fold.
        std::vector<Predictions> var_test;
        for (const DecodeVariant& d : result.variants) {
          trained.model.mutable_info().config = d.apply(c);
          const auto pv = predict_set(trained.model, val_set);
          var_test.push_back(predict_set(trained.model, test_set));
          fold.variant_val.push_back(compute_metrics(pv, val_set.labels, true));
          fold.variant_test.push_back(compute_metrics(var_test.back(), test_set.labels, true));
          if (selection_score(fold.variant_val.back()) >
              selection_score(fold.variant_val[fold.selected]))
            fold.selected = int(fold.variant_val.size()) - 1;
        }
        for (std::size_t v = 0; v < var_test.size(); ++v) append(all_variant[v], var_test[v]);
        append(all_sel, var_test[fold.selected]);
        if (log)
          log("  decoding picked on validation session: " +
              result.variants[fold.selected].name);
      }
      if (log)
        log("  " + architecture_name(arch) + ": best epoch " +
            std::to_string(trained.model.info().best_epoch) + " of " +
            std::to_string(trained.model.info().epochs));
    }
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
  for (const auto& p : all_variant) result.variant_pooled.push_back(compute_metrics(p, all_labels, true));
  if (result.has_classical) result.classical = compute_metrics(all_classical, all_labels, true);
  return result;
}

}  // namespace clearbag::learn
