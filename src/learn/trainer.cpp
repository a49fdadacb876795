#include "clearbag/learn/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <numeric>
#include <random>

#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/learn/augment.hpp"
#include "model_impl.hpp"

namespace clearbag::learn {

LabelledSet make_labelled_set(const std::vector<Session>& sessions) {
  LabelledSet set;
  for (const Session& s : sessions) {
    if (s.labels.size() != s.frames.size())
      throw InputError("session " + std::to_string(s.index) + " has no labels (grasp_targets_" +
                       std::to_string(s.index) + ".npy) to train or evaluate on");
    for (std::size_t i = 0; i < s.frames.size(); ++i) {
      set.frames.push_back(to_net_frame(
          s.frames[i], "session " + std::to_string(s.index) + " frame " + std::to_string(i)));
      GraspLabel l = s.labels[i];
      l.theta_deg = rad_to_deg(wrap_half_turn(deg_to_rad(l.theta_deg)));
      set.labels.push_back(l);
    }
    set.sessions.push_back(s.index);
  }
  return set;
}

GraspLabel mean_label(const std::vector<GraspLabel>& labels) {
  GraspLabel m;
  if (labels.empty()) return m;
  double c = 0, s = 0;
  for (const GraspLabel& l : labels) {
    m.u_px += l.u_px;
    m.v_px += l.v_px;
    c += std::cos(2 * deg_to_rad(l.theta_deg));
    s += std::sin(2 * deg_to_rad(l.theta_deg));
  }
  m.u_px /= labels.size();
  m.v_px /= labels.size();
  m.theta_deg = rad_to_deg(wrap_half_turn(0.5 * std::atan2(s, c)));
  return m;
}

namespace {
// Copies of all parameters and buffers, to keep the best epoch's weights.
std::vector<torch::Tensor> snapshot(detail::GraspNet& net) {
  std::vector<torch::Tensor> s;
  for (const auto& p : net.parameters()) s.push_back(p.detach().clone());
  for (const auto& b : net.buffers()) s.push_back(b.detach().clone());
  return s;
}
void restore(detail::GraspNet& net, const std::vector<torch::Tensor>& s) {
  torch::NoGradGuard no_grad;
  std::size_t i = 0;
  for (auto& p : net.parameters()) p.copy_(s[i++]);
  for (auto& b : net.buffers()) b.copy_(s[i++]);
}

double set_loss(GraspModel::Impl& m, const LabelledSet& set, int batch) {
  torch::NoGradGuard no_grad;
  m.net->eval();
  double total = 0;
  for (std::size_t a = 0; a < set.frames.size(); a += batch) {
    const std::size_t b = std::min(set.frames.size(), a + batch);
    const std::vector<NetFrame> frames(set.frames.begin() + a, set.frames.begin() + b);
    const std::vector<GraspLabel> labels(set.labels.begin() + a, set.labels.begin() + b);
    const auto out = m.net->forward(detail::make_batch_input(frames, m.info.stats));
    total += detail::loss(m.info.architecture, out, labels, m.info.config).item<double>() *
             double(b - a);
  }
  return total / double(set.frames.size());
}
}  // namespace

double evaluate_loss(GraspModel& model, const LabelledSet& set) {
  if (set.frames.empty()) throw InputError("evaluate_loss: empty set");
  return set_loss(model.impl(), set, 64);
}

TrainResult train_model(const LabelledSet& train, const LabelledSet& val, const LearnConfig& config,
                        const EpochCallback& on_epoch) {
  config.validate();
  if (train.frames.empty()) throw InputError("train_model: the training set has no frames");
  set_num_threads(config.threads);  // LibTorch and OpenBLAS (model.hpp)

  ModelInfo info;
  info.architecture = config.architecture;
  info.config = config;
  info.stats = compute_norm_stats(train.frames);
  info.train_label_mean = mean_label(train.labels);
  info.train_sessions = train.sessions;
  info.val_sessions = val.sessions;
  const int epochs = config.effective_epochs();
  info.epochs = epochs;
  GraspModel model(info);  // seeds LibTorch with config.seed, then initialises the weights
  GraspModel::Impl& m = model.impl();

  torch::optim::Adam opt(m.net->parameters(),
                         torch::optim::AdamOptions(config.effective_learning_rate())
                             .weight_decay(config.weight_decay));
  std::mt19937 rng(config.seed);
  std::vector<std::size_t> order(train.frames.size());
  std::iota(order.begin(), order.end(), 0);

  std::vector<EpochRecord> curve;
  std::vector<torch::Tensor> best;
  double best_val = std::numeric_limits<double>::infinity();
  int best_epoch = 0;
  for (int epoch = 1; epoch <= epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    // Cosine decay of the step size for the heatmap net; the paper net keeps a constant one.
    if (config.architecture == Architecture::kHeatmap) {
      const double lr =
          config.effective_learning_rate() * 0.5 * (1 + std::cos(kPi * (epoch - 1) / epochs));
      for (auto& g : opt.param_groups())
        static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
    }
    std::shuffle(order.begin(), order.end(), rng);
    m.net->train();
    double sum = 0;
    std::size_t seen = 0;
    for (std::size_t a = 0; a < order.size(); a += config.batch_size) {
      const std::size_t b = std::min(order.size(), a + std::size_t(config.batch_size));
      std::vector<NetFrame> frames;
      std::vector<GraspLabel> labels;
      for (std::size_t k = a; k < b; ++k) {
        LabelledFrame lf{train.frames[order[k]], train.labels[order[k]]};
        if (config.augment) lf = random_augment(lf, rng, config.max_shift_px, config.augment_flips);
        frames.push_back(std::move(lf.frame));
        labels.push_back(lf.label);
      }
      opt.zero_grad();
      const auto out = m.net->forward(detail::make_batch_input(frames, m.info.stats));
      auto l = detail::loss(config.architecture, out, labels, config);
      l.backward();
      opt.step();
      sum += l.item<double>() * double(b - a);
      seen += b - a;
    }
    EpochRecord r;
    r.epoch = epoch;
    r.train_loss = sum / double(seen);
    r.val_loss = val.frames.empty() ? std::nan("") : set_loss(m, val, 64);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    curve.push_back(r);
    // Best checkpoint by validation loss (by the last epoch without a validation set).
    const bool is_best = val.frames.empty() ? true : r.val_loss < best_val;
    if (is_best) {
      best_val = val.frames.empty() ? r.train_loss : r.val_loss;
      best_epoch = epoch;
      best = snapshot(*m.net);
    }
    if (on_epoch) on_epoch(r, epochs, is_best);
  }
  restore(*m.net, best);
  m.net->eval();
  m.info.best_epoch = best_epoch;
  m.info.best_val_loss = val.frames.empty() ? std::nan("") : best_val;
  return {std::move(model), std::move(curve)};
}

void write_curve_csv(const std::string& path, const std::vector<EpochRecord>& curve) {
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write the training curve");
  out << "epoch,train_loss,val_loss,seconds\n";
  for (const auto& r : curve)
    out << r.epoch << "," << r.train_loss << "," << r.val_loss << "," << r.seconds << "\n";
  if (!out) throw InputError(path + ": failed writing the training curve");
}

}  // namespace clearbag::learn
