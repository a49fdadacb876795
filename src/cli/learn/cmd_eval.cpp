// clearbag eval: evaluates a learned model (or cross-validates both networks) on labelled sessions,
// with the classical planner and "predict the training mean" beside it (module learn).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/io/paper_dataset.hpp"
#include "clearbag/learn/evaluate.hpp"
#include "clearbag/learn/learned_planner.hpp"
#include "clearbag/vision/classical_planner.hpp"
#include "commands.hpp"
#include "number_list.hpp"

namespace clearbag::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
// The classical planner (vision module, default config; pixel sizes scale to the 64x36 frames) as
// a baseline, through the GraspPlanner interface.
std::unique_ptr<GraspPlanner> make_classical_baseline() {
  return vision::make_classical_planner("classical", vision::ClassicalConfig{});
}
const char* kNoClassical = "classical planner not available in this build";

json metrics_json(const learn::Metrics& m) {
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"frames", m.frames},
          {"no_grasp", m.no_grasp},
          {"mean_px", num(m.mean_px)},
          {"median_px", num(m.median_px)},
          {"mean_angle_deg", num(m.mean_angle_deg)},
          {"hit_rate", m.hit_rate},
          {"top3_hit_rate", m.top3_hit_rate ? json(*m.top3_hit_rate) : json(nullptr)}};
}

void print_header() {
  std::printf("%-34s %6s %8s %9s %10s %8s %8s\n", "planner", "frames", "mean_px", "median_px",
              "angle_deg", "hit", "top3");
}
void print_row(const std::string& name, const learn::Metrics& m) {
  char top3[16] = "-";
  if (m.top3_hit_rate) std::snprintf(top3, sizeof top3, "%.1f %%", 100 * *m.top3_hit_rate);
  std::printf("%-34s %6d %8.2f %9.2f %10.1f %6.1f %% %8s%s\n", name.c_str(), m.frames, m.mean_px,
              m.median_px, m.mean_angle_deg, 100 * m.hit_rate, top3,
              m.no_grasp ? ("  (" + std::to_string(m.no_grasp) + " without a grasp)").c_str() : "");
}

struct EvalFlags {
  std::string model;
  std::string data = learn::default_training_data_dir();
  std::string sessions;
  std::string sheet = "out/learn_eval_sheet.png";
  bool json_out = false;
  bool per_frame = false;
  std::string rank, angle;
  double peak_distance = 0;
  bool flips = false, no_test_flips = false;
  bool no_coords = false, coords = false, no_flips = false;
  double sigma = 0;
  std::string sigmas, snaps;
  double snap = -1;
  int cross_validate = 0;
  int ensemble = 1;
  bool hedges = false;
  double hedge_temperature = -1, hedge_confidence = -1, hedge_shrink = -1;
  int epochs = 0;
  unsigned seed = 1;
};

void run_cross_validation(const EvalFlags& f) {
  learn::LearnConfig c;
  if (!f.rank.empty()) c.rank = learn::parse_ranking(f.rank);
  c.epochs = f.epochs;
  c.seed = f.seed;
  if (f.coords && f.no_coords) throw InputError("--coords and --no-coords contradict");
  c.coord_channels = f.coords;
  c.augment_flips = !f.no_flips;
  if (f.sigma > 0) c.heatmap_sigma_px = f.sigma;
  const auto idx = f.sessions.empty() ? std::vector<int>{} : parse_index_list(f.sessions);
  const auto sessions = read_sessions(f.data, idx);
  auto log = [](const std::string& s) { std::cerr << s << "\n"; };
  const std::vector<double> sigmas = parse_numbers("--sigmas", f.sigmas);
  const std::vector<double> snaps = parse_numbers("--snaps", f.snaps);
  const auto r =
      learn::cross_validate(sessions, f.cross_validate, c, make_classical_baseline, log,
                            learn::CrossValidationSearch{sigmas, snaps, f.ensemble, f.hedges});
  if (f.json_out) {
    json j;
    j["folds_k"] = f.cross_validate;
    j["data"] = f.data;
    j["epochs"] = f.epochs;
    j["seed"] = f.seed;
    j["heatmap_sigmas_px"] = sigmas.empty() ? std::vector<double>{c.heatmap_sigma_px} : sigmas;
    j["snap_radii_px"] = snaps.empty() ? std::vector<double>{0.0} : snaps;
    j["ensemble"] = f.ensemble;
    j["heatmap"] = metrics_json(r.heatmap);
    j["heatmap_expected_distance"] = metrics_json(r.heatmap_expected_distance);
    j["heatmap_median"] = metrics_json(r.heatmap_median);
    j["heatmap_selected"] = metrics_json(r.heatmap_selected);
    j["heatmap_selected_deployable"] = metrics_json(r.heatmap_selected_deployable);
    j["heatmap_selected_mean_px"] = metrics_json(r.heatmap_selected_mean_px);
    j["hedges"] = f.hedges;
    for (std::size_t b = 0; b < r.budgets.size(); ++b)
      j["heatmap_selected_budget"][r.budgets[b].name] = metrics_json(r.heatmap_selected_budget[b]);
    for (std::size_t v = 0; v < r.variants.size(); ++v)
      j["heatmap_variants"][r.variants[v].name] = metrics_json(r.variant_pooled[v]);
    j["paper"] = metrics_json(r.paper);
    j["baselines"]["mean"] = metrics_json(r.mean);
    j["baselines"]["classical"] = r.has_classical ? metrics_json(r.classical) : json(nullptr);
    if (!r.has_classical) j["note"] = kNoClassical;
    for (const auto& fold : r.folds) {
      json fj{{"test_sessions", fold.test_sessions},
              {"val_sessions", fold.val_sessions},
              {"train_sessions", fold.train_sessions},
              {"heatmap", metrics_json(fold.heatmap)},
              {"heatmap_expected_distance", metrics_json(fold.heatmap_expected_distance)},
              {"heatmap_median", metrics_json(fold.heatmap_median)},
              {"paper", metrics_json(fold.paper)},
              {"mean", metrics_json(fold.mean)}};
      if (!fold.variant_test.empty()) {
        fj["selected_variant"] = r.variants[fold.selected].name;
        fj["heatmap_selected"] = metrics_json(fold.variant_test[fold.selected]);
        fj["selected_deployable_variant"] = r.variants[fold.selected_deployable].name;
        fj["heatmap_selected_deployable"] =
            metrics_json(fold.variant_test[fold.selected_deployable]);
        fj["selected_mean_px_variant"] = r.variants[fold.selected_mean_px].name;
        fj["heatmap_selected_mean_px"] = metrics_json(fold.variant_test[fold.selected_mean_px]);
        for (std::size_t b = 0; b < r.budgets.size(); ++b)
          fj["selected_budget_variant"][r.budgets[b].name] =
              r.variants[fold.selected_budget[b]].name;
        for (std::size_t v = 0; v < r.variants.size(); ++v) {
          fj["variants_val"][r.variants[v].name] = metrics_json(fold.variant_val[v]);
          fj["variants_test"][r.variants[v].name] = metrics_json(fold.variant_test[v]);
        }
      }
      if (fold.has_classical) fj["classical"] = metrics_json(fold.classical);
      j["folds"].push_back(fj);
    }
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf(
      "cross-validation by session, %d folds, pooled over %d held-out frames (pixels at 64x36)\n",
      f.cross_validate, r.heatmap.frames);
  print_header();
  print_row("heatmap (clearbag)", r.heatmap);
  print_row("heatmap, ranked by expected dist.", r.heatmap_expected_distance);
  print_row("heatmap, geometric median first", r.heatmap_median);
  print_row("heatmap, decoding picked on val.", r.heatmap_selected);
  print_row("heatmap, deployable pick on val.", r.heatmap_selected_deployable);
  print_row("heatmap, least val. mean px pick", r.heatmap_selected_mean_px);
  for (std::size_t b = 1; b < r.budgets.size(); ++b)
    print_row("heatmap, " + r.budgets[b].name + " pick on val.", r.heatmap_selected_budget[b]);
  print_row("paper (GraspNetSmall)", r.paper);
  print_row("baseline: training mean", r.mean);
  if (r.has_classical)
    print_row("baseline: classical", r.classical);
  else
    std::printf("baseline: classical: %s\n", kNoClassical);
  std::printf(
      "\nheatmap decode variants, pooled (for reference only: picking one by these "
      "figures would tune on the test folds)\n");
  for (std::size_t v = 0; v < r.variants.size(); ++v) {
    int picked = 0;
    for (const auto& fold : r.folds) picked += fold.selected == int(v);
    print_row("  " + r.variants[v].name + " (picked " + std::to_string(picked) + "x)",
              r.variant_pooled[v]);
  }
  for (std::size_t i = 0; i < r.folds.size(); ++i) {
    const auto& fold = r.folds[i];
    std::string t;
    for (int k : fold.test_sessions) t += (t.empty() ? "" : ",") + std::to_string(k);
    std::printf("\nfold %zu: test sessions %s\n", i + 1, t.c_str());
    print_row("  heatmap", fold.heatmap);
    print_row("  heatmap, expected distance", fold.heatmap_expected_distance);
    print_row("  heatmap, median first", fold.heatmap_median);
    if (!fold.variant_test.empty()) {
      print_row("  heatmap, picked: " + r.variants[fold.selected].name,
                fold.variant_test[fold.selected]);
      print_row("  deployable pick: " + r.variants[fold.selected_deployable].name,
                fold.variant_test[fold.selected_deployable]);
      print_row("  least mean px pick: " + r.variants[fold.selected_mean_px].name,
                fold.variant_test[fold.selected_mean_px]);
    }
    print_row("  paper", fold.paper);
    print_row("  training mean", fold.mean);
    if (fold.has_classical) print_row("  classical", fold.classical);
  }
}
}  // namespace

void add_eval_command(CLI::App& app) {
  auto f = std::make_shared<EvalFlags>();
  auto* cmd = app.add_subcommand("eval",
                                 "Evaluate a learned model on labelled sessions, with baselines; "
                                 "or cross-validate by session");
  cmd->add_option("--model", f->model,
                  "Model file (default: the default model, trained at first use)");
  cmd->add_option("--data", f->data, "Data set folder (paper npy format)")->capture_default_str();
  cmd->add_option(
      "--sessions", f->sessions,
      "Sessions to evaluate on (default: the model's validation sessions when --data is the "
      "folder it was trained from, else all)");
  cmd->add_option("--sheet", f->sheet, "Contact sheet PNG (label green, prediction red)")
      ->capture_default_str();
  cmd->add_option(
      "--rank", f->rank,
      "Heatmap net: order proposals by peak | hit_mass | expected_distance | median | coverage "
      "(default: as trained)");
  cmd->add_option("--angle", f->angle,
                  "Heatmap net: proposal angles from the net | edge (default: as trained)");
  cmd->add_option("--peak-distance", f->peak_distance,
                  "Heatmap net: peaks closer than this are one grasp [px at 64x36] (default: as "
                  "trained)");
  cmd->add_flag("--flips", f->flips,
                "Heatmap net: average the maps over mirror images and the half turn (the "
                "default for models whose file does not say otherwise)");
  cmd->add_flag("--no-test-flips", f->no_test_flips,
                "Heatmap net: decode the frame's own map only, without test-time flips");
  cmd->add_flag("--json", f->json_out, "Print one JSON object");
  cmd->add_flag("--per-frame", f->per_frame, "Also print each frame's predicted grasp");
  cmd->add_option(
      "--cross-validate", f->cross_validate,
      "K: cross-validate both networks by session in K folds over --sessions (default all)");
  cmd->add_option("--epochs", f->epochs,
                  "Epochs per training run with --cross-validate (0 = defaults)");
  cmd->add_option("--seed", f->seed, "Seed for --cross-validate");
  cmd->add_flag("--coords", f->coords,
                "With --cross-validate: heatmap net with the u, v coordinate input channels (off "
                "by default)");
  cmd->add_flag("--no-coords", f->no_coords,
                "With --cross-validate: heatmap net without the u, v coordinate input channels "
                "(the default)");
  cmd->add_option("--sigma", f->sigma,
                  "With --cross-validate: heatmap label Gaussian sigma [px at 64x36] (0 = 3)");
  cmd->add_option("--sigmas", f->sigmas,
                  "With --cross-validate: several label sigmas, e.g. 3,5: one heatmap net each per "
                  "fold, the validation session picks sigma and decoding (the plain rows use the "
                  "first)");
  cmd->add_option("--ensemble", f->ensemble,
                  "With --cross-validate: also train N heatmap nets per sigma (seeds S, S+1, ...) "
                  "and score their ensemble (averaged maps) as decode variants eN_...")
      ->capture_default_str();
  cmd->add_option("--snaps", f->snaps,
                  "With --cross-validate: snap-to-edge radii to try [px], e.g. 0,2 (default 0)");
  cmd->add_option("--snap", f->snap,
                  "Heatmap net: move proposals to the strongest colour edge within PX (0 = off; "
                  "default: as trained)");
  cmd->add_flag("--hedges", f->hedges,
                "With --cross-validate: also score the hedged decodings (best grasp = the "
                "tempered map's geometric median when the map is diffuse) and pick the "
                "deployable decoding with the least validation mean px per fold");
  cmd->add_option("--hedge-temperature", f->hedge_temperature,
                  "Heatmap net: hedged best grasp, temperature T of the map p^(1/T) whose "
                  "geometric median becomes the best grasp (0 = off; default: as trained)");
  cmd->add_option("--hedge-confidence", f->hedge_confidence,
                  "Heatmap net: hedge when the first proposal's score is below this (> 1: "
                  "always; default: as trained)");
  cmd->add_option("--hedge-shrink", f->hedge_shrink,
                  "Heatmap net: move a hedged point this fraction toward the training label mean "
                  "(0-1; default: as trained)");
  cmd->add_flag("--no-flips", f->no_flips,
                "With --cross-validate: augment without mirroring / half turns");
  cmd->callback([f] {
    if (f->cross_validate > 0) {
      run_cross_validation(*f);
      exit_code() = kExitOk;
      return;
    }
    const std::string model_path =
        f->model.empty()
            ? learn::ensure_default_model([](const std::string& s) { std::cerr << s << "\n"; })
            : f->model;
    auto model = learn::GraspModel::load(model_path);
    auto& mc = model.mutable_info().config;
    if (!f->rank.empty()) mc.rank = learn::parse_ranking(f->rank);
    if (!f->angle.empty()) mc.angle_source = learn::parse_angle_source(f->angle);
    if (f->peak_distance > 0) mc.peak_min_distance_px = f->peak_distance;
    if (f->flips && f->no_test_flips) throw InputError("--flips and --no-test-flips contradict");
    if (f->flips) mc.test_time_flips = true;
    if (f->no_test_flips) mc.test_time_flips = false;
    if (f->snap >= 0) mc.snap_to_edge_px = f->snap;
    if (f->hedge_temperature >= 0) mc.hedge_temperature = f->hedge_temperature;
    if (f->hedge_confidence >= 0) mc.hedge_confidence = f->hedge_confidence;
    if (f->hedge_shrink >= 0) mc.hedge_shrink = f->hedge_shrink;
    mc.validate();
    const auto& info = model.info();
    // Session numbers name sessions of the model's own data folder only (a model trained on
    // synthetic frames evaluated on real ones shares no session with them).
    std::error_code ec1, ec2;
    const bool same_data =
        fs::weakly_canonical(info.data_dir, ec1) == fs::weakly_canonical(f->data, ec2);
    std::vector<int> idx;
    if (!f->sessions.empty())
      idx = parse_index_list(f->sessions);
    else if (!info.val_sessions.empty() && same_data)
      idx = info.val_sessions;
    const auto set = learn::make_labelled_set(read_sessions(f->data, idx));
    for (int k : set.sessions)
      for (int t : info.train_sessions)
        if (k == t && same_data)
          std::cerr << "warning: session " << k << " was used to train " << model_path << "\n";
    const bool multi = info.architecture == learn::Architecture::kHeatmap;
    const auto pred = learn::predict_set(model, set);
    const auto m = learn::compute_metrics(pred, set.labels, multi);
    const auto mean_m = learn::compute_metrics(
        learn::predict_constant(info.train_label_mean, set.frames.size()), set.labels, false);
    std::optional<learn::Metrics> classical_m;
    if (auto cp = make_classical_baseline())
      classical_m = learn::compute_metrics(learn::predict_planner(*cp, set), set.labels, true);
    if (!f->sheet.empty()) {
      if (fs::path(f->sheet).has_parent_path())
        fs::create_directories(fs::path(f->sheet).parent_path());
      learn::write_contact_sheet(f->sheet, set, pred);
    }
    if (f->json_out) {
      json j = metrics_json(m);
      j["model"] = model_path;
      j["architecture"] = learn::architecture_name(info.architecture);
      j["sessions"] = set.sessions;
      j["baselines"]["mean"] = metrics_json(mean_m);
      j["baselines"]["classical"] = classical_m ? metrics_json(*classical_m) : json(nullptr);
      if (!classical_m) j["note"] = kNoClassical;
      if (!f->sheet.empty()) j["contact_sheet"] = f->sheet;
      if (f->per_frame) {
        for (std::size_t i = 0; i < pred.size(); ++i) {
          json pj{{"label", {set.labels[i].u_px, set.labels[i].v_px, set.labels[i].theta_deg}}};
          for (const auto& p : pred[i])
            pj["proposals"].push_back({{"u_px", p.uv_px.x()},
                                       {"v_px", p.uv_px.y()},
                                       {"theta_deg", rad_to_deg(p.theta_image_rad)},
                                       {"score", p.score.value_or(0.0)}});
          j["per_frame"].push_back(pj);
        }
      }
      std::cout << j.dump(2) << "\n";
    } else {
      if (f->per_frame) {
        std::printf("%5s %22s %30s\n", "frame", "label (u, v, deg)",
                    "best prediction (u, v, deg, score)");
        for (std::size_t i = 0; i < pred.size(); ++i) {
          const auto& l = set.labels[i];
          if (pred[i].empty()) {
            std::printf("%5zu %6.1f %6.1f %6.1f   no grasp\n", i, l.u_px, l.v_px, l.theta_deg);
            continue;
          }
          const auto& p = pred[i][0];
          std::printf("%5zu %6.1f %6.1f %6.1f   %6.1f %6.1f %6.1f %6.3f\n", i, l.u_px, l.v_px,
                      l.theta_deg, p.uv_px.x(), p.uv_px.y(), rad_to_deg(p.theta_image_rad),
                      p.score.value_or(0.0));
        }
      }
      std::string s;
      for (int k : set.sessions) s += (s.empty() ? "" : ",") + std::to_string(k);
      std::printf("%s (%s) on sessions %s of %s (pixels at 64x36)\n", model_path.c_str(),
                  learn::architecture_name(info.architecture).c_str(), s.c_str(), f->data.c_str());
      print_header();
      print_row(learn::architecture_name(info.architecture), m);
      print_row("baseline: training mean", mean_m);
      if (classical_m)
        print_row("baseline: classical", *classical_m);
      else
        std::printf("baseline: classical: %s\n", kNoClassical);
      if (!f->sheet.empty()) std::printf("contact sheet: %s\n", f->sheet.c_str());
    }
    exit_code() = kExitOk;
  });
}

}  // namespace clearbag::cli
