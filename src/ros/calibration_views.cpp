#include "clearbag/ros/calibration_views.hpp"

#include <cmath>

#include "clearbag/calib/calibration_poses.hpp"
#include "clearbag/core/errors.hpp"

namespace clearbag::ros {

void CalibrationViewsConfig::validate() const {
  auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  auto need = [](bool ok, const char* what) {
    if (!ok) throw ConfigError(std::string("calibration_views/") + what);
  };
  need(!pose_file.empty(), "pose_file: expected the pose list file (docs/calibration.md)");
  need(!output_dir.empty(), "output_dir: expected a folder");
  need(positive(speed_ratio) && speed_ratio <= 1.0, "speed_ratio: expected (0, 1]");
  need(positive(gain_1_s), "gain_1_s: expected > 0 1/s");
  need(positive(tolerance_rad), "tolerance_rad: expected > 0 rad");
  need(std::isfinite(settle_s) && settle_s >= 0, "settle_s: expected >= 0 s");
  need(positive(still_rad_s), "still_rad_s: expected > 0 rad/s");
  need(positive(move_timeout_s), "move_timeout_s: expected > 0 s");
  need(positive(frame_timeout_s), "frame_timeout_s: expected > 0 s");
  need(!color_topic.empty() && !info_topic.empty(), "color_topic, info_topic: expected topics");
  need(board_squares_x >= 3 && board_squares_y >= 3, "board_squares_x, board_squares_y: >= 3");
  need(positive(board_square_m) && positive(board_marker_m) && board_marker_m < board_square_m,
       "board_square_m, board_marker_m: expected 0 < marker < square [m]");
}

const char* to_string(CalibrationPhase phase) {
  switch (phase) {
    case CalibrationPhase::kMoving:
      return "moving";
    case CalibrationPhase::kSettling:
      return "settling";
    case CalibrationPhase::kRecording:
      return "recording";
    case CalibrationPhase::kDone:
      return "done";
    case CalibrationPhase::kRefused:
      return "refused";
    case CalibrationPhase::kFailed:
      return "failed";
  }
  return "";
}

CalibrationViewsBehaviour::CalibrationViewsBehaviour(
    const control::ArmModel& model, const control::RobotCell& cell, std::vector<JointVector> poses,
    const CalibrationViewsConfig& config, const control::ControllerConfig& limits, ViewSink& sink)
    : model_(model), cell_(cell), poses_(std::move(poses)), config_(config), sink_(sink) {
  config_.validate();
  if (poses_.empty()) throw ConfigError("calibration_views: the pose list is empty");
  control::HomingConfig hc;
  hc.gain_1_s = config_.gain_1_s;
  hc.speed_ratio = config_.speed_ratio;
  hc.tolerance_rad = config_.tolerance_rad;
  control::ControllerConfig cc = limits;
  cc.floor_z_m = cell_.floor_z_m;
  for (const JointVector& q : poses_) moves_.emplace_back(model_, q, hc, cc);
}

bool CalibrationViewsBehaviour::finished() const {
  return phase_ == CalibrationPhase::kDone || phase_ == CalibrationPhase::kRefused ||
         phase_ == CalibrationPhase::kFailed;
}

JointVector CalibrationViewsBehaviour::step(const JointState& state,
                                            const std::vector<ProposalSet>&, double dt_s, Robot&) {
  if (!checked_) {  // before the first command: the whole path from where the arm is
    checked_ = true;
    phase_start_s_ = state.stamp_s;
    if (auto why = calib::check_calibration_path(model_, cell_, state.q_rad, poses_)) {
      phase_ = CalibrationPhase::kRefused;
      failure_ = *why;
      return JointVector::Zero();
    }
    try {
      sink_.restart();  // this run's views replace the previous run's
    } catch (const InputError& e) {
      phase_ = CalibrationPhase::kFailed;
      failure_ = e.what();
      return JointVector::Zero();
    }
  }
  switch (phase_) {
    case CalibrationPhase::kMoving:
      return move(state, dt_s);
    case CalibrationPhase::kSettling:
      settle(state);
      break;
    case CalibrationPhase::kRecording:
      record(state);
      break;
    default:
      break;
  }
  return JointVector::Zero();
}

JointVector CalibrationViewsBehaviour::move(const JointState& state, double dt_s) {
  control::HomingController& m = moves_[index_];
  if (state.stamp_s - phase_start_s_ > config_.move_timeout_s) {
    phase_ = CalibrationPhase::kFailed;
    failure_ = "pose " + std::to_string(index_ + 1) + " not reached within " +
               std::to_string(config_.move_timeout_s) + " s";
    return JointVector::Zero();
  }
  if (!m.at_home(state.q_rad)) {
    m.set_period_s(dt_s);
    return m.step(state.q_rad);
  }
  phase_ = CalibrationPhase::kSettling;
  still_since_s_ = state.stamp_s;
  q_still_ = state.q_rad;
  return JointVector::Zero();
}

void CalibrationViewsBehaviour::settle(const JointState& state) {
  const bool still = state.qdot_rad_s.allFinite() &&
                     state.qdot_rad_s.cwiseAbs().maxCoeff() < config_.still_rad_s &&
                     (state.q_rad - q_still_).cwiseAbs().maxCoeff() < config_.tolerance_rad;
  if (!still) {  // still moving (or drifting): the stillness begins again here
    still_since_s_ = state.stamp_s;
    q_still_ = state.q_rad;
  }
  if (state.stamp_s - phase_start_s_ > config_.move_timeout_s) {
    phase_ = CalibrationPhase::kFailed;
    failure_ = "the arm did not keep still at pose " + std::to_string(index_ + 1);
    return;
  }
  if (state.stamp_s - still_since_s_ >= config_.settle_s) phase_ = CalibrationPhase::kRecording;
}

void CalibrationViewsBehaviour::record(const JointState& state) {
  control::KinematicsWorkspace ws(model_);
  control::forward_kinematics(model_, state.q_rad, ws);
  std::string why;
  switch (sink_.record(index_, state, ws.X_WH, why)) {
    case ViewSink::Status::kPending:
      return;
    case ViewSink::Status::kFailed:
      phase_ = CalibrationPhase::kFailed;
      failure_ = "view " + std::to_string(index_ + 1) + ": " + why;
      return;
    case ViewSink::Status::kRecorded:
      ++recorded_;
      ++index_;
      phase_start_s_ = state.stamp_s;
      phase_ = index_ == poses_.size() ? CalibrationPhase::kDone : CalibrationPhase::kMoving;
      return;
  }
}

}  // namespace clearbag::ros
