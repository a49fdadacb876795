// clearbag train: trains a learned grasp planner on labelled sessions (module learn).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "clearbag/core/errors.hpp"
#include "clearbag/io/paper_dataset.hpp"
#include "clearbag/learn/learned_planner.hpp"
#include "clearbag/learn/trainer.hpp"
#include "commands.hpp"

namespace clearbag::cli {

namespace fs = std::filesystem;

namespace {
struct TrainFlags {
  std::string data = learn::default_training_data_dir();
  std::string sessions = "0-6";
  std::string val_sessions = "7-8";
  std::string model = "heatmap";
  std::string out;  // empty = learn::default_model_path()
  std::string curve;
  int epochs = 0;
  unsigned seed = 1;
  int threads = 1;
  bool no_augment = false;
  bool no_flips = false;
  bool no_coords = false, coords = false;
  double sigma = 0;
  bool quiet = false;
};

// --sessions: "all" = every session in the folder (minus the validation ones), else a list.
// --val-sessions: "last:N" = the last N sessions in the folder, else a list ("" = none).
std::vector<int> parse_sessions(const std::string& spec, const std::string& dir) {
  if (spec == "all") return list_sessions(dir);
  if (spec.rfind("last:", 0) == 0) {
    const auto all = list_sessions(dir);
    int n = 0;
    try {
      n = std::stoi(spec.substr(5));
    } catch (const std::exception&) {
      n = -1;
    }
    if (n < 1 || n >= int(all.size()))
      throw InputError("--val-sessions " + spec + ": N must be in [1, " +
                       std::to_string(int(all.size()) - 1) + "] for the " +
                       std::to_string(all.size()) + " sessions in " + dir);
    return std::vector<int>(all.end() - n, all.end());
  }
  return parse_index_list(spec);
}

std::string bar(int done, int total, int width = 24) {
  const int filled = total > 0 ? done * width / total : width;
  return "[" + std::string(filled, '#') + std::string(width - filled, '.') + "]";
}
}  // namespace

void add_train_command(CLI::App& app) {
  auto f = std::make_shared<TrainFlags>();
  std::string names;
  for (const auto& n : learn::architecture_names()) names += (names.empty() ? "" : " | ") + n;
  auto* cmd = app.add_subcommand(
      "train", "Train a learned grasp planner on labelled sessions (paper npy format)");
  cmd->add_option("--data", f->data, "Data set folder (sessions in the paper's npy format)")
      ->capture_default_str();
  cmd->add_option("--sessions", f->sessions,
                  "Training sessions, e.g. 0-6 or 0,2,4; all = every session in --data except "
                  "the validation ones")
      ->capture_default_str();
  cmd->add_option("--val-sessions", f->val_sessions,
                  "Validation sessions (best checkpoint), e.g. 7-8; last:N = the folder's last N "
                  "sessions; '' for none")
      ->capture_default_str();
  cmd->add_option("--model", f->model,
                  "Architecture: " + names + " (heatmap: clearbag's multi-modal net)")
      ->capture_default_str();
  cmd->add_option("--out", f->out,
                  "Model file to write (default: " + learn::default_model_path() +
                      "; used when no model is named only if the repository ships none, see "
                      "clearbag eval --help / docs/learn.md)");
  cmd->add_option("--curve", f->curve,
                  "Training curve prefix: writes PREFIX.csv and PREFIX.png (default: the --out "
                  "path without extension + _curve)");
  cmd->add_option("--epochs", f->epochs, "Epochs (0 = architecture default: paper 50, heatmap 20)")
      ->capture_default_str();
  cmd->add_option("--seed", f->seed, "Seed for weights, shuffling and augmentation")
      ->capture_default_str();
  cmd->add_option("--threads", f->threads, "LibTorch threads (1 = deterministic for a seed)")
      ->capture_default_str();
  cmd->add_flag("--no-augment", f->no_augment, "Train without augmentation");
  cmd->add_flag("--no-flips", f->no_flips, "Augment without mirroring / half turns");
  cmd->add_flag("--coords", f->coords,
                "Heatmap net with the u, v coordinate input channels (a position prior; off by "
                "default)");
  cmd->add_flag("--no-coords", f->no_coords,
                "Heatmap net without the u, v coordinate input channels (the default)");
  cmd->add_option("--sigma", f->sigma,
                  "Heatmap net: label Gaussian sigma [px at 64x36] (0 = default 3)");
  cmd->add_flag("--quiet", f->quiet, "No progress bar");
  cmd->callback([f] {
    learn::LearnConfig c;
    c.architecture = learn::parse_architecture(f->model);
    c.epochs = f->epochs;
    c.seed = f->seed;
    c.threads = f->threads;
    c.augment = !f->no_augment;
    c.augment_flips = !f->no_flips;
    if (f->coords && f->no_coords) throw InputError("--coords and --no-coords contradict");
    c.coord_channels = f->coords;
    if (f->sigma > 0) c.heatmap_sigma_px = f->sigma;
    c.validate();
    const auto val_idx =
        f->val_sessions.empty() ? std::vector<int>{} : parse_sessions(f->val_sessions, f->data);
    auto train_idx = parse_sessions(f->sessions, f->data);
    if (f->sessions == "all")
      train_idx.erase(
          std::remove_if(
              train_idx.begin(), train_idx.end(),
              [&](int k) { return std::find(val_idx.begin(), val_idx.end(), k) != val_idx.end(); }),
          train_idx.end());
    if (train_idx.empty()) throw InputError("--sessions " + f->sessions + ": no training sessions");
    for (int k : val_idx)
      for (int t : train_idx)
        if (k == t)
          throw InputError("--val-sessions and --sessions share session " + std::to_string(k));
    const auto train = learn::make_labelled_set(read_sessions(f->data, train_idx));
    const auto val = val_idx.empty() ? learn::LabelledSet{}
                                     : learn::make_labelled_set(read_sessions(f->data, val_idx));
    const std::string out = f->out.empty() ? learn::default_model_path() : f->out;
    std::string curve = f->curve;
    if (curve.empty())
      curve = (fs::path(out).parent_path() / fs::path(out).stem()).string() + "_curve";
    std::cerr << "training " << f->model << " on " << train.frames.size() << " frames (sessions "
              << f->sessions << "), validating on " << val.frames.size() << " frames (sessions "
              << (f->val_sessions.empty() ? "none" : f->val_sessions) << "), "
              << c.effective_epochs() << " epochs, seed " << c.seed << ", " << c.threads
              << " thread(s)\n";
    auto progress = [f](const learn::EpochRecord& r, int total, bool best) {
      if (f->quiet) return;
      char line[160];
      std::snprintf(line, sizeof line, "epoch %3d/%d %s train %.4f  val %.4f %s %.1f s", r.epoch,
                    total, bar(r.epoch, total).c_str(), r.train_loss, r.val_loss,
                    best ? "*best" : "     ", r.seconds);
      std::cerr << line << "\n";
    };
    auto result = learn::train_model(train, val, c, progress);
    result.model.mutable_info().data_dir = f->data;
    result.model.save(out);
    learn::write_curve_csv(curve + ".csv", result.curve);
    learn::write_curve_png(curve + ".png", result.curve,
                           f->model + " net: loss per epoch (seed " + std::to_string(c.seed) + ")");
    const auto& info = result.model.info();
    std::cout << "wrote " << out << " (" << f->model << ", " << result.model.parameter_count()
              << " parameters; kept epoch " << info.best_epoch << " of " << info.epochs;
    if (!val.frames.empty()) std::cout << ", validation loss " << info.best_val_loss;
    std::cout << ")\nwrote " << curve << ".csv and " << curve << ".png\n";
    exit_code() = kExitOk;
  });
}

}  // namespace clearbag::cli
