// Trials in the MuJoCo world (built only with the simulator). Each physics run is ~14 s of sim
// time, so this file keeps to four of them, and one short one.
#ifdef CLEARBAG_HAVE_SIM
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>

#include "clearbag/control/robot_cell.hpp"
#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/sim/mujoco_robot.hpp"
#include "clearbag/sim/world.hpp"
#include "clearbag/trials/pinch.hpp"
#include "clearbag/trials/sim_dataset.hpp"
#include "clearbag/trials/sim_trial.hpp"
#include "clearbag/vision/border_planner.hpp"
#include "clearbag/vision/classical_planner.hpp"
#include "common/reachability_script.hpp"
#include "common/test_util.hpp"

using namespace clearbag;
using namespace clearbag::trials;
namespace fs = std::filesystem;

namespace {
SimTrialConfig config_for(sim::BagState bag, sim::TipMaterial tips, std::uint64_t seed) {
  SimTrialConfig c;
  c.world.bag = bag;
  c.world.tips = tips;
  c.world.seed = seed;
  c.cache_dir = "";  // settle afresh (a cached state steps differently: docs/trials.md)
  return c;
}

// Across the highest crease of the settled bag (ground truth), at grasp height.
std::optional<GraspPose> crease_grasp(const sim::World& world) {
  const auto crease = world.highest_crease();
  if (!crease) return std::nullopt;
  GraspPose g;
  g.p_WG = crease->first;
  g.p_WG.z() = -0.015;
  g.theta_rad = wrap_half_turn(std::atan2(crease->second.y(), crease->second.x()));
  return g;
}

PlannerFactory classical() {
  return [](const std::string& name) -> std::unique_ptr<GraspPlanner> {
    if (name == "border") return std::make_unique<vision::BorderPlanner>();
    return vision::make_classical_planner(name);
  };
}
}  // namespace

// The world knows no controller, so its table height is its own field; a world made without the
// system configuration (scripted pinches, `lab calibrate`) must stand its table where the robot
// cell's is, as the trials and the ROS sim node set it.
TEST(SimGrasp, TheWorldsDefaultTableIsTheRobotCells) {
  EXPECT_EQ(sim::SimConfig{}.table_z_m, control::RobotCell{}.table_z_m);
  EXPECT_EQ(SimTrialConfig{}.world.table_z_m, control::RobotCell{}.table_z_m);
}

// The executor on the simulated arm at the highest crease of a crumpled bag (ground truth), with
// rubber tips: the bag is lifted to (0.6, 0.2, 0.5) m and held.
TEST(SimGrasp, ScriptedGraspOnAKnownCreaseSucceeds) {
  const auto c = config_for(sim::BagState::kCrumpled, sim::TipMaterial::kRubber, 0);
  sim::World world(c.world);
  ASSERT_TRUE(world.prepare(c.cache_dir)) << world.status().reason;
  const auto g = crease_grasp(world);
  ASSERT_TRUE(g);
  const auto r = execute_sim_grasp(world, *g, c, /*place_at_pregrasp=*/true);
  EXPECT_EQ(r.failure, FailureMode::kNone) << r.details.dump(2);
  EXPECT_EQ(r.details["landed_on"], "crease");
  EXPECT_TRUE(r.execution.success) << r.execution.abort_reason;
  EXPECT_GT(r.details["n_caught"].get<int>(), 0);
  EXPECT_GT(r.details["lifted_fraction"].get<double>(), 0.5);
  EXPECT_FALSE(r.details.contains("collision")) << r.details.dump(2);
  std::cout << "pads on the table during the grasp: at most " << r.details["max_pad_table_force_n"]
            << " N\n";
}

// The world knows nothing of the executor's phases: through a whole grasp by the trial's executor
// every film slide joint keeps the one damping of the model (BagParams::film_damping_n_s_m), in
// the lift as in every other phase. A short, low lift keeps the test quick.
TEST(SimGrasp, TheFilmDampingIsTheSameInEveryPhaseOfTheExecutor) {
  auto c = config_for(sim::BagState::kCrumpled, sim::TipMaterial::kRubber, 0);
  c.loop.executor.lift_position_m = Eigen::Vector3d(0.55, 0.1, 0.15);
  c.loop.executor.lift_duration_s = 1.0;  // stretched by the 0.15 m/s cap
  c.loop.executor.hold_s = 0.5;
  sim::World world(c.world);
  ASSERT_TRUE(world.prepare(c.cache_dir)) << world.status().reason;
  const auto g = crease_grasp(world);
  ASSERT_TRUE(g);
  const mjModel* m = world.model();
  const int film_dof = m->jnt_dofadr[m->body_jntadr[mj_name2id(m, mjOBJ_BODY, "film_0")]];
  const double c_film = c.world.bag_params.film_damping_n_s_m;
  int lift_cycles = 0, other_cycles = 0;
  double lift_duration_s = 0;
  const auto r = execute_sim_grasp(
      world, *g, c, true, [&](const control::ExecutorCommand& cmd, const JointState&) {
        if (cmd.phase == control::ExecutorPhase::kLift) {
          ++lift_cycles;
          lift_duration_s = cmd.move_duration_s;
        } else {
          ++other_cycles;
        }
        for (int k = 0; k < 3; ++k)
          ASSERT_EQ(m->dof_damping[film_dof + k], c_film) << control::to_string(cmd.phase);
      });
  EXPECT_TRUE(r.execution.success) << r.execution.abort_reason << "\n" << r.details.dump(2);
  EXPECT_GT(lift_cycles, 100);
  EXPECT_GT(other_cycles, 100);
  EXPECT_GT(lift_duration_s, 1.0) << "the cap stretches the lift";
}

// 20 cm beside the bag the fingers close on nothing: a miss, by the executor and by ground truth,
// and no collision (the finger ends stay above the table). Then, from the same settled state, a
// scripted descent 3 cm into the table (the workspace floor lowered so that the controller lets
// it): the pads press on the table during the descent, a `collision`.
TEST(SimGrasp, ScriptedGraspBesideTheBagMissesAndADescentIntoTheTableCollides) {
  const auto c = config_for(sim::BagState::kCrumpled, sim::TipMaterial::kRubber, 0);
  sim::World world(c.world);
  ASSERT_TRUE(world.prepare(c.cache_dir)) << world.status().reason;
  const sim::SimState settled = world.save_state();
  GraspPose g;
  g.p_WG = world.X_WO().translation() + Eigen::Vector3d(0.0, -0.20, 0.0);
  g.p_WG.z() = -0.015;
  g.theta_rad = 0.3;
  ASSERT_EQ(world.classify_point(g.p_WG), sim::SpotLabel::kOffBag);
  const auto r = execute_sim_grasp(world, g, c, true);
  EXPECT_EQ(r.failure, FailureMode::kMissed) << r.details.dump(2);
  EXPECT_EQ(r.details["n_caught"].get<int>(), 0);
  EXPECT_FALSE(r.execution.success);
  EXPECT_FALSE(r.details.contains("collision")) << r.details.dump(2);
  EXPECT_EQ(r.details["max_arm_table_contacts"].get<int>(), 0);

  world.restore_state(settled);
  auto into = c;
  into.loop.executor.controller.floor_z_m = -0.10;
  into.loop.executor.descend_duration_s = 1.0;
  into.loop.executor.settle_timeout_s = 0.5;
  GraspPose deep = g;
  deep.p_WG.z() = c.world.table_z_m - 0.02;  // the finger ends ~3 cm below the table top
  const auto d = execute_sim_grasp(world, deep, into, true);
  EXPECT_EQ(d.failure, FailureMode::kCollision) << d.details.dump(2);
  ASSERT_TRUE(d.details.contains("collision"));
  EXPECT_EQ(d.details["collision"]["phase"], "descend");
  EXPECT_GT(d.details["collision"]["pad_table_force_n"].get<double>() +
                d.details["collision"]["arm_table_contacts"].get<double>(),
            0.0);
}

// The whole pinch-fidelity trial (rendered frames, the border planner, de-noiser, executor) twice
// with the same spec, the first settling the bag afresh (and saving it to an empty cache), the
// second loading that state from the cache: the same record (determinism, and a cached state
// steps like the fresh one). The border planner, on simulated frames, aims at the seal by ground
// truth. Kept short: 1 s of frames, a low lift and a 0.5 s hold.
TEST(SimTrial, PinchTrialIsDeterministicPerSeedFreshOrCached) {
  const TrialSpec spec{"border", Tips::kRubber, Bag::kFlat, 1, Fidelity::kPinch};
  auto c = config_for(sim::BagState::kFlat, sim::TipMaterial::kRubber, 1);
  c.cache_dir =
      (fs::temp_directory_path() / ("clearbag_trial_cache_" + std::to_string(::getpid()))).string();
  fs::remove_all(c.cache_dir);
  c.loop.max_perceive_s = 1.0;
  c.loop.executor.lift_position_m = Eigen::Vector3d(0.55, 0.1, 0.15);
  c.loop.executor.hold_s = 0.5;
  const auto a = run_sim_trial(spec, c, classical());  // settles, saves
  ASSERT_FALSE(fs::is_empty(c.cache_dir)) << "no state was cached";
  const auto b = run_sim_trial(spec, c, classical());  // loads
  fs::remove_all(c.cache_dir);
  EXPECT_FALSE(a.details["settled_from_cache"].get<bool>());
  EXPECT_TRUE(b.details["settled_from_cache"].get<bool>());
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.failure, b.failure);
  EXPECT_EQ(a.landed_on, b.landed_on);
  ASSERT_EQ(a.grasp.has_value(), b.grasp.has_value());
  if (a.grasp) {
    EXPECT_EQ(a.grasp->p_WG, b.grasp->p_WG);
    EXPECT_EQ(a.grasp->theta_rad, b.grasp->theta_rad);
    EXPECT_GT(a.details["frames"].get<int>(), 0);
    EXPECT_EQ(a.details["frames"], b.details["frames"]);
    EXPECT_EQ(a.details["n_caught"], b.details["n_caught"]);
    EXPECT_EQ(a.details["lifted_fraction"], b.details["lifted_fraction"]);
    EXPECT_EQ(a.details["transitions"], b.details["transitions"]);
    EXPECT_EQ(a.landed_on, "edge");  // the planner's aim, by ground truth
    EXPECT_LT(a.details["seal_distance_m"].get<double>(), 0.008);
  }
  EXPECT_TRUE(a.grasp.has_value()) << a.details.dump(2);
  EXPECT_NE(a.failure, FailureMode::kUnstable) << a.details.dump(2);
}

TEST(SimTrial, RejectsAnUnknownFidelity) {
  // The spec holds an enum: an unknown fidelity is refused where it is parsed, naming it.
  const std::string msg = test::config_error([] { parse_fidelity("quick", "--fidelity"); });
  EXPECT_NE(msg.find("quick"), std::string::npos) << msg;
  EXPECT_NE(msg.find("--fidelity"), std::string::npos) << msg;
}
// A label of `sim dataset`, read back from the npy files and mapped to W through the camera model,
// replays as a success from a freshly prepared world.
TEST(SimDataset, LabelsReplayAsSuccesses) {
  DatasetConfig c;
  c.n = 1;
  c.first_seed = 0;
  c.bags = "crumpled";
  c.tips = "rubber";
  c.max_candidates = 0;  // only the ground-truth crease: one pinch
  c.out_dir =
      (fs::temp_directory_path() / ("clearbag_dataset_" + std::to_string(::getpid()))).string();
  fs::remove_all(c.out_dir);
  const auto results = make_sim_dataset(c, classical());
  ASSERT_EQ(results.size(), 1u);
  ASSERT_GE(results[0].successes, 1) << "no verified label for crumpled seed 0 (rubber)";
  const Session s = read_session(c.out_dir, 0);
  ASSERT_EQ(s.frames.size(), 1u);
  EXPECT_EQ(s.frames[0].color_bgr.cols, 64);
  EXPECT_EQ(s.frames[0].color_bgr.rows, 36);

  sim::SimConfig wc = c.world;
  wc.bag = sim::BagState::kCrumpled;
  wc.tips = sim::TipMaterial::kRubber;
  wc.seed = 0;
  sim::World world(wc);
  ASSERT_TRUE(world.prepare(c.cache_dir));
  world.restore_state(world.save_state());
  const auto cam = world.camera_model();
  const Eigen::Vector2d uv = data_to_full_px({s.labels[0].u_px, s.labels[0].v_px});
  const auto p_W = cam->pixel_to_world(uv);
  ASSERT_TRUE(p_W);
  const GraspPose g{*p_W, cam->image_angle_to_yaw(uv, s.labels[0].theta_deg * M_PI / 180.0)};
  const auto r = sim::run_scripted_pinch(world, g);
  EXPECT_EQ(r.outcome, sim::GraspOutcome::kSuccess) << sim::to_string(r.outcome);
  // The label says whether it held the bag through the ball, as its replay does.
  const auto labels = nlohmann::json::parse(test::slurp(fs::path(c.out_dir) / "labels_0.json"));
  ASSERT_FALSE(labels.at("labels_ranked").empty());
  EXPECT_EQ(labels["labels_ranked"][0].at("ball_held").get<bool>(), r.ball_held);
  // Resume: a second call skips the finished sample.
  const auto again = make_sim_dataset(c, classical());
  EXPECT_TRUE(again[0].skipped);
}
// The reachability scene (tests/common/reachability_script.hpp) on the MuJoCo arm in process: the
// same pipeline object, with frames stamped by the world's clock while the arm holds still,
// replaces the unreachable decision by the same reachable cluster as on the kinematic robot
// (GraspPipeline.ReplacesAnUnreachableDecision...) and the ROS control node
// (EndToEnd.ReachabilityChoiceThroughRos...). Only the choice is run: it is made in the first
// cycle after the decision, from the arm's measured state.
TEST(SimPipeline, ReplacesAnUnreachableDecisionByTheReachableClusterOnTheMujocoRobot) {
  auto c = config_for(sim::BagState::kFlat, sim::TipMaterial::kRubber, 1);
  sim::World world(c.world);
  ASSERT_TRUE(world.prepare(c.cache_dir)) << world.status().reason;
  sim::MujocoRobot robot(world, 0.005);
  FunctionCamera camera([&] { return world.time_s(); },
                        [](double) {
                          RgbdFrame f;
                          f.color_bgr = cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 0, 0));
                          return f;
                        });
  test::ScriptedPlanner planner;
  const control::ArmModel model(clearbag::sawyer_description());
  pipeline::GraspPipeline p(model, test::reachability_scene_config());
  pipeline::run_pipeline(p, robot, &camera, &planner, {}, true, pipeline::RunUntil::kDecided);
  ASSERT_TRUE(p.decided());
  EXPECT_EQ(p.perception().frames, 29);
  EXPECT_LT((p.perception().decision->cluster.pose.p_WG - test::unreachable_grasp().p_WG).norm(),
            1e-9);
  const pipeline::PipelineCommand cmd = p.step(robot.read_state());
  EXPECT_TRUE(cmd.executing);
  const auto& choice = p.outcome().choice;
  ASSERT_TRUE(choice);
  EXPECT_TRUE(choice->replaced);
  ASSERT_EQ(choice->tried.size(), 2u);
  EXPECT_EQ(choice->tried[0].abort, control::AbortReason::kLiftPoseNotReached)
      << choice->tried[0].message;
  EXPECT_LT((choice->grasp.p_WG - test::reachable_grasp().p_WG).norm(), 1e-9);
  EXPECT_NEAR(choice->grasp.theta_rad, test::reachable_grasp().theta_rad, 0.05);
  std::printf("[ measured ] MuJoCo robot: chose (%.9f, %.9f) m, %.6f rad after %zu dry runs\n",
              choice->grasp.p_WG.x(), choice->grasp.p_WG.y(), choice->grasp.theta_rad,
              choice->tried.size());
}
#endif  // CLEARBAG_HAVE_SIM

namespace {
// Noise of one frame: the noisy frame minus the base, colour as float per channel.
cv::Mat color_noise_of(const RgbdFrame& f, const RgbdFrame& b) {
  cv::Mat a, c;
  f.color_bgr.convertTo(a, CV_32FC3);
  b.color_bgr.convertTo(c, CV_32FC3);
  return cv::Mat(a - c).reshape(1, 1);
}
double correlation(const cv::Mat& x, const cv::Mat& y) {
  cv::Scalar mx, sx, my, sy;
  cv::meanStdDev(x, mx, sx);
  cv::meanStdDev(y, my, sy);
  const cv::Mat dx = x - mx[0], dy = y - my[0];
  return cv::mean(dx.mul(dy))[0] / (sx[0] * sy[0]);
}
}  // namespace

// Every frame's noise is fresh: independent of the previous frame's (per pixel), with the
// configured sigmas and dropout share, on a base that stays unchanged.
TEST(SensorNoise, FreshEveryFrameWithTheConfiguredSigmasAndDropout) {
  RgbdFrame b;
  b.color_bgr = cv::Mat(360, 640, CV_8UC3, cv::Scalar::all(128));  // no saturation
  b.depth_m = cv::Mat(360, 640, CV_32FC1, cv::Scalar(0.8));
  const SimTrialConfig c;
  cv::RNG rng(99);
  sim::SensorNoiseBuffers buffers;
  std::vector<RgbdFrame> frames;
  for (int k = 0; k < 4; ++k)
    frames.push_back(sim::with_sensor_noise(b, c.sensor_noise, rng, buffers));
  ASSERT_EQ(cv::countNonZero(b.color_bgr.reshape(1) != 128), 0);  // the base is left as it was
  ASSERT_EQ(cv::countNonZero(b.depth_m != 0.8f), 0);
  const double n_px = static_cast<double>(b.depth_m.total());
  for (int k = 0; k < 4; ++k) {
    EXPECT_NE(frames[k].color_bgr.data, b.color_bgr.data);  // fresh images, not the base's pixels
    const cv::Mat n = color_noise_of(frames[k], b);
    cv::Scalar mean, sd;
    cv::meanStdDev(n, mean, sd);
    EXPECT_NEAR(mean[0], 0.0, 0.02) << k;
    // N(0, 3) rounded to integers: std sqrt(9 + 1/12) = 3.014.
    EXPECT_NEAR(sd[0],
                std::sqrt(c.sensor_noise.color_sigma * c.sensor_noise.color_sigma + 1.0 / 12), 0.02)
        << k;
    const cv::Mat valid = frames[k].depth_m > 0.f;
    EXPECT_NEAR(1.0 - cv::countNonZero(valid) / n_px, c.sensor_noise.depth_dropout, 0.005) << k;
    cv::Mat dz = frames[k].depth_m - b.depth_m;
    cv::meanStdDev(dz, mean, sd, valid);
    EXPECT_NEAR(mean[0], 0.0, 3e-5) << k;
    EXPECT_NEAR(sd[0], c.sensor_noise.depth_sigma_m, 0.02 * c.sensor_noise.depth_sigma_m) << k;
    // Normal, not just the right sigma: 68.3 % within one sigma, 95.4 % within two.
    const cv::Mat az = cv::abs(dz);
    const double n_valid = cv::countNonZero(valid);
    EXPECT_NEAR(cv::countNonZero((az < c.sensor_noise.depth_sigma_m) & valid) / n_valid, 0.6827,
                0.005)
        << k;
    EXPECT_NEAR(cv::countNonZero((az < 2 * c.sensor_noise.depth_sigma_m) & valid) / n_valid, 0.9545,
                0.003)
        << k;
    if (k == 0) continue;
    // Consecutive frames: uncorrelated colour noise, depth noise and dropout (a noise field
    // reused or accumulated across frames would correlate).
    EXPECT_LT(std::abs(correlation(n, color_noise_of(frames[k - 1], b))), 0.01) << k;
    const cv::Mat both = valid & (frames[k - 1].depth_m > 0.f);
    cv::Mat z0 = frames[k - 1].depth_m - b.depth_m, z1 = dz;
    cv::Mat x, y;
    z0.copyTo(x, both);
    z1.copyTo(y, both);
    EXPECT_LT(
        std::abs(correlation(x.reshape(1, 1), y.reshape(1, 1)) * n_px / cv::countNonZero(both)),
        0.01)
        << k;
    const double drop_both = cv::countNonZero(~valid & ~(frames[k - 1].depth_m > 0.f)) / n_px;
    EXPECT_NEAR(drop_both, c.sensor_noise.depth_dropout * c.sensor_noise.depth_dropout, 0.003) << k;
  }
}

// The noise is a function of the rng's state alone (two draws a frame); invalid readings stay
// invalid, noise never makes a depth negative, colour saturates instead of wrapping.
TEST(SensorNoise, DeterministicPerSeedAndKeepsInvalidReadingsInvalid) {
  RgbdFrame b;
  b.color_bgr.create(72, 128, CV_8UC3);
  b.depth_m.create(72, 128, CV_32FC1);
  cv::RNG init(7);
  init.fill(b.color_bgr, cv::RNG::UNIFORM, 0, 256);
  init.fill(b.depth_m, cv::RNG::UNIFORM, -0.2, 1.2);  // negative and zero readings are invalid
  b.color_bgr.row(0).setTo(cv::Scalar(0, 255, 0));
  b.depth_m.row(1).setTo(0.001f);  // noise pushes about 40 % below 0
  b.depth_m.at<float>(2, 2) = std::numeric_limits<float>::quiet_NaN();
  const SimTrialConfig c;
  sim::SensorNoiseBuffers buffers;
  cv::RNG r1(5), r2(5), r3(6), twice(5);
  const RgbdFrame f1 = sim::with_sensor_noise(b, c.sensor_noise, r1, buffers),
                  f2 = sim::with_sensor_noise(b, c.sensor_noise, r2, buffers);
  const RgbdFrame f3 = sim::with_sensor_noise(b, c.sensor_noise, r3, buffers);
  EXPECT_EQ(cv::norm(f1.color_bgr, f2.color_bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(std::memcmp(f1.depth_m.data, f2.depth_m.data, f1.depth_m.total() * sizeof(float)), 0);
  EXPECT_GT(cv::norm(f1.color_bgr, f3.color_bgr, cv::NORM_L1), 0.0);  // another seed, other noise
  twice.next();
  twice.next();
  EXPECT_EQ(r1.state, twice.state);  // two draws a frame
  int below_zero = 0;
  for (int v = 0; v < b.depth_m.rows; ++v)
    for (int u = 0; u < b.depth_m.cols; ++u) {
      const float d = b.depth_m.at<float>(v, u), z = f1.depth_m.at<float>(v, u);
      ASSERT_GE(z, 0.f) << v << " " << u;
      if (!(d > 0.f)) ASSERT_EQ(z, 0.f) << v << " " << u;
      if (v == 1 && z == 0.f) ++below_zero;
    }
  EXPECT_GT(below_zero, 128 * 0.15);  // dropout alone would give 15 %
  const cv::Mat row0 = f1.color_bgr.row(0).reshape(1);
  for (int u = 0; u < row0.cols; ++u) {
    const int want_max = u % 3 == 1 ? 255 : 20;  // base 255 stays near the top, base 0 near 0
    const int want_min = u % 3 == 1 ? 235 : 0;
    ASSERT_LE(row0.at<std::uint8_t>(0, u), want_max) << u;
    ASSERT_GE(row0.at<std::uint8_t>(0, u), want_min) << u;
  }
}

TEST(SensorNoise, RejectsOtherImageTypes) {
  RgbdFrame b;
  b.color_bgr = cv::Mat(8, 8, CV_32FC3, cv::Scalar::all(0));
  cv::RNG rng(1);
  sim::SensorNoiseBuffers buffers;
  EXPECT_THROW(sim::with_sensor_noise(b, sim::SensorNoiseConfig{}, rng, buffers), InputError);
}

TEST(KinematicDryRun, FlagsAGraspWhoseLiftEndsAtTheWristLimitAndPassesAReachableOne) {
  // Tape + flat seed 2 of a sweep without the turn before carrying: the de-noiser's decision
  // (0.518, -0.0096) m at 0.56 rad was lifted by the bag but the executor never reached the lift
  // pose (joint_limit); the second cluster (0.596, 0.039) m at 0.437 rad completed in the
  // simulator. That wrist limit came from turning to the lift's yaw while carrying; with the turn
  // before carrying (ExecutorConfig::turn_before_carrying, the default) the executor takes the
  // grasp's other half turn and the first grasp completes.
  sim::SimConfig cfg;
  cfg.bag = sim::BagState::kFlat;
  cfg.tips = sim::TipMaterial::kTape;
  cfg.seed = 2;
  const sim::World world(cfg);  // only its robot (q_neutral) is used: no settling needed
  SimTrialConfig c;
  c.loop.executor.turn_before_carrying = false;  // as in that sweep
  GraspPose at_limit;
  at_limit.p_WG = Eigen::Vector3d(0.5180784863139076, -0.00962266510183578, -0.015);
  at_limit.theta_rad = 0.5640992905535729;
  const std::string why = kinematic_dry_run(world, at_limit, c);
  EXPECT_NE(why.find("lift pose"), std::string::npos) << why;
  GraspPose reachable;
  reachable.p_WG = Eigen::Vector3d(0.5962558741506168, 0.03919162273948748, -0.015);
  reachable.theta_rad = 0.43700339345559486;
  EXPECT_EQ(kinematic_dry_run(world, reachable, c), "");
  c.loop.executor.turn_before_carrying = true;
  EXPECT_EQ(kinematic_dry_run(world, at_limit, c), "");
}
