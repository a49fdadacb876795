// Tests of the simulated world: one robot description shared with the controller, bag states,
// stability checks, camera geometry, state save/restore, scripted grasps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <set>

#include "clearbag/control/kinematics.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/sim/camera_setup.hpp"
#include "clearbag/sim/mujoco_errors.hpp"
#include "clearbag/sim/mujoco_robot.hpp"
#include "clearbag/sim/world.hpp"
#include "clearbag/trials/pinch.hpp"
#include "common/test_util.hpp"

namespace clearbag::sim {
namespace {

// FK by composing the description's link transforms along the chain, then the tool offset.
Eigen::Isometry3d description_fk(const clearbag::RobotDescription& d, const JointVector& q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  int i = 0;
  for (const auto& link : d.chain) X = X * link.transform(link.revolute ? q[i++] : 0.0);
  return X * d.X_HE;
}

JointVector random_configuration(const clearbag::RobotDescription& d, std::mt19937& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const JointVector lo = d.lower_limits(), hi = d.upper_limits();
  JointVector q;
  for (int i = 0; i < kArmDof; ++i) q[i] = lo[i] + (hi[i] - lo[i]) * U(rng);
  return q;
}

// One world shared by the tests that only need the model (compiling it takes a second or two).
World& shared_world() {
  static World w(SimConfig{});
  return w;
}

void expect_stable(const World& w) { EXPECT_FALSE(w.status().unstable) << w.status().reason; }

TEST(SimRobotDescription, MujocoToolSiteEqualsDescriptionForwardKinematics) {
  World& w = shared_world();
  std::mt19937 rng(7);
  for (int n = 0; n < 25; ++n) {
    const JointVector q = random_configuration(w.robot(), rng);
    w.set_arm_configuration(q);
    const Eigen::Isometry3d X_ref = description_fk(w.robot(), q);
    const Eigen::Isometry3d X_mj = w.X_WE();
    EXPECT_LT((X_mj.translation() - X_ref.translation()).norm(), 1e-6) << "q = " << q.transpose();
    EXPECT_LT((X_mj.linear() - X_ref.linear()).norm(), 1e-6) << "q = " << q.transpose();
  }
}

TEST(SimRobotDescription, MujocoSiteJacobianMatchesFiniteDifferencesOfDescription) {
  World& w = shared_world();
  const mjModel* m = w.model();
  mjData* d = w.data();
  const int site = mj_name2id(m, mjOBJ_SITE, "tool");
  std::mt19937 rng(11);
  for (int n = 0; n < 10; ++n) {
    const JointVector q = random_configuration(w.robot(), rng);
    w.set_arm_configuration(q);
    std::vector<mjtNum> jp(3 * m->nv), jr(3 * m->nv);
    mj_jacSite(m, d, jp.data(), jr.data(), site);
    const auto joints = w.robot().joints();
    for (int i = 0; i < kArmDof; ++i) {
      const int dof = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, joints[i]->joint_name.c_str())];
      const double h = 1e-6;
      JointVector qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Eigen::Isometry3d Xp = description_fk(w.robot(), qp),
                              Xm = description_fk(w.robot(), qm);
      const Eigen::Vector3d v_fd = (Xp.translation() - Xm.translation()) / (2 * h);
      const Eigen::AngleAxisd aa(Xp.linear() * Xm.linear().transpose());
      const Eigen::Vector3d w_fd = aa.angle() * aa.axis() / (2 * h);
      for (int r = 0; r < 3; ++r) {
        EXPECT_NEAR(jp[r * m->nv + dof], v_fd[r], 1e-5) << "joint " << i << " row " << r;
        EXPECT_NEAR(jr[r * m->nv + dof], w_fd[r], 1e-5) << "joint " << i << " row " << r;
      }
    }
  }
}

TEST(SimRobotDescription, ControllerKinematicsAgreeWithMujoco) {
  // The controller's FK and Jacobian (clearbag::control) against MuJoCo's site pose and mj_jacSite
  // on the model generated from the same description.
  World& w = shared_world();
  const mjModel* m = w.model();
  mjData* d = w.data();
  const int site = mj_name2id(m, mjOBJ_SITE, "tool");
  const control::ArmModel arm(w.robot());
  control::KinematicsWorkspace ws(arm);
  control::Jacobian67 J;
  const auto joints = w.robot().joints();
  std::mt19937 rng(23);
  for (int n = 0; n < 20; ++n) {
    const JointVector q = random_configuration(w.robot(), rng);
    w.set_arm_configuration(q);
    control::forward_kinematics(arm, q, ws);
    control::jacobian_WE(arm, ws, J);
    EXPECT_LT((ws.X_WE.translation() - w.X_WE().translation()).norm(), 1e-6);
    EXPECT_LT((ws.X_WE.linear() - w.X_WE().linear()).norm(), 1e-6);
    std::vector<mjtNum> jp(3 * m->nv), jr(3 * m->nv);
    mj_jacSite(m, d, jp.data(), jr.data(), site);
    for (int i = 0; i < kArmDof; ++i) {
      const int dof = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, joints[i]->joint_name.c_str())];
      for (int r = 0; r < 3; ++r) {
        EXPECT_NEAR(J(r, i), jp[r * m->nv + dof], 1e-8) << "joint " << i;
        EXPECT_NEAR(J(3 + r, i), jr[r * m->nv + dof], 1e-8) << "joint " << i;
      }
    }
  }
}

TEST(SimConfig, ValidateNamesTheBadField) {
  SimConfig c;
  c.timestep_s = -1;
  const std::string c_error = test::config_error([&] { c.validate(); });
  EXPECT_NE(c_error.find("timestep_s"), std::string::npos) << "'" << c_error << "'";
  SimConfig b;
  b.bag_params.nodes_x = 2;
  EXPECT_THROW(b.validate(), ConfigError);
  SimConfig yaw;
  yaw.bag_params.zip_yaw_sd_rad = -0.1;
  const std::string yaw_error = test::config_error([&] { yaw.validate(); });
  EXPECT_NE(yaw_error.find("zip_yaw_sd_rad"), std::string::npos) << "'" << yaw_error << "'";
  SimConfig tol;
  tol.solver_tolerance = 0.0;
  const std::string tol_error = test::config_error([&] { tol.validate(); });
  EXPECT_NE(tol_error.find("solver_tolerance"), std::string::npos) << "'" << tol_error << "'";
  SimConfig ep;
  ep.episode_timestep_s = 0.01;
  const std::string ep_error = test::config_error([&] { ep.validate(); });
  EXPECT_NE(ep_error.find("episode_timestep_s"), std::string::npos) << "'" << ep_error << "'";
  for (double bad : {0.0, -1.0, std::nan(""), 0.011}) {
    SimConfig damp;
    damp.bag_params.film_damping_n_s_m = bad;
    const std::string damp_error = test::config_error([&] { damp.validate(); });
    EXPECT_NE(damp_error.find("film_damping_n_s_m"), std::string::npos) << "'" << damp_error << "'";
  }
  SimConfig dx;
  dx.bag_params.mean_center_dx_m = std::nan("");
  EXPECT_THROW(dx.validate(), ConfigError);
  EXPECT_THROW(parse_tip_material("velcro"), ConfigError);
  EXPECT_EQ(parse_bag_state("crumpled"), BagState::kCrumpled);
}

TEST(SimCapture, TapePadsHoldTheSealAndFoldsByTheirOwnSharesAndRubberByTheWholeSqueeze) {
  CaptureParams cp;
  cp.tape_fold_force_share = 0.02;
  cp.tape_seal_force_share = 0.3;
  const double mu_tape = tip_material_params(TipMaterial::kTape).friction;
  const double mu_rubber = tip_material_params(TipMaterial::kRubber).friction;
  EXPECT_DOUBLE_EQ(anchor_force_cap_n(cp, TipMaterial::kTape, true, 10.0), mu_tape * 10.0 * 0.3);
  EXPECT_DOUBLE_EQ(anchor_force_cap_n(cp, TipMaterial::kTape, false, 10.0), mu_tape * 10.0 * 0.02);
  for (bool bead : {true, false})
    EXPECT_DOUBLE_EQ(anchor_force_cap_n(cp, TipMaterial::kRubber, bead, 10.0), mu_rubber * 10.0);
  for (double bad : {-0.1, 1.5, std::nan("")}) {
    SimConfig c;
    c.capture.tape_seal_force_share = bad;
    const std::string e = test::config_error([&] { c.validate(); });
    EXPECT_NE(e.find("tape_seal_force_share"), std::string::npos) << "'" << e << "'";
  }
}

TEST(SimCamera, TargetPointIsAtTheImageCentreWithThePapersScale) {
  const CameraParams p;
  const PinholeCameraModel cam = make_camera_model(p, -0.015);
  const auto uv = cam.world_to_pixel(p.p_W_target);
  ASSERT_TRUE(uv);
  EXPECT_NEAR(uv->x(), 639.5, 1e-6);
  EXPECT_NEAR(uv->y(), 359.5, 1e-6);
  // 1 cm along +x_W is +22 px in u (image u along +x_W); along +y_W goes up the image.
  const auto ux = cam.world_to_pixel(p.p_W_target + Eigen::Vector3d(0.005, 0, 0));
  const auto ux0 = cam.world_to_pixel(p.p_W_target - Eigen::Vector3d(0.005, 0, 0));
  EXPECT_NEAR(ux->x() - ux0->x(), 22.0, 0.05);
  const auto uy = cam.world_to_pixel(p.p_W_target + Eigen::Vector3d(0, 0.01, 0));
  EXPECT_LT(uy->y(), uv->y());
  // About 0.45 m away, tilted 30 degrees from vertical.
  const Eigen::Isometry3d X_WC = camera_pose_X_WC(p);
  EXPECT_NEAR((X_WC.translation() - p.p_W_target).norm(), 0.45, 1e-9);
  EXPECT_NEAR(std::acos(-X_WC.linear().col(2).z()), 30.0 * M_PI / 180.0, 1e-3);
}

TEST(SimWorld, RunawayVelocityMakesTheEpisodeUnstableWithTheSeed) {
  SimConfig c;
  c.seed = 42;
  World w(c);
  EXPECT_TRUE(w.step(5));
  const int dof = w.model()->nv - 1;  // a film particle
  w.data()->qvel[dof] = 100.0;
  EXPECT_FALSE(w.step(1));
  EXPECT_TRUE(w.status().unstable);
  EXPECT_NE(w.status().reason.find("seed 42"), std::string::npos) << w.status().reason;
  EXPECT_FALSE(w.step(1)) << "an unstable world stays stopped";
}

TEST(SimWorld, OneStepKickOverTheSpeedCapIsNotARunawayButASustainedOneIs) {
  SimConfig c;
  c.seed = 44;
  World w(c);
  EXPECT_TRUE(w.step(5));
  const int dof = w.model()->nv - 1;          // a film particle
  const double kick = 1.2 * c.max_speed_m_s;  // over the cap, under twice it
  int kicks_left = 1;
  // The observer runs after the step, before the check: as a contact's one-step kick would.
  w.set_step_observer([&] {
    if (kicks_left > 0) {
      w.data()->qvel[dof] = kick;
      --kicks_left;
    }
  });
  EXPECT_TRUE(w.step(c.max_speed_steps + 2)) << w.status().reason;
  EXPECT_DOUBLE_EQ(w.status().peak_speed, kick);
  EXPECT_EQ(w.status().peak_speed_dof, dof);

  kicks_left = c.max_speed_steps;  // the same speed, held step after step
  EXPECT_FALSE(w.step(c.max_speed_steps + 2));
  EXPECT_TRUE(w.status().unstable);
  EXPECT_NE(w.status().reason.find("dof " + std::to_string(dof)), std::string::npos)
      << w.status().reason;
  EXPECT_NE(w.status().reason.find(std::to_string(c.max_speed_steps) + " steps in a row"),
            std::string::npos)
      << w.status().reason;
}

TEST(SimWorld, MujocoErrorInAStepEndsTheEpisodeAsUnstableWithTheMessage) {
  SimConfig c;
  c.seed = 43;
  World w(c);
  const SimState start = w.save_state();
  int observed = 0;
  // The observer runs inside the step; a fatal MuJoCo error there stands for one in mj_step.
  w.set_step_observer([&] {
    if (++observed == 3) mju_error("probe error from the test");
  });
  EXPECT_FALSE(w.step(10)) << "the world must stop, not exit the process";
  EXPECT_EQ(observed, 3);
  EXPECT_TRUE(w.status().unstable);
  EXPECT_NE(w.status().reason.find("seed 43: MuJoCo error: probe error from the test"),
            std::string::npos)
      << w.status().reason;
  EXPECT_EQ(w.data()->pstack, 0);
  EXPECT_FALSE(w.step(1)) << "an unstable world stays stopped";
  w.set_step_observer({});
  w.restore_state(start);
  EXPECT_TRUE(w.step(5)) << w.status().reason;
}

// MuJoCo's own handlers would print, write MUJOCO_LOG.TXT into the working directory, wait for
// Enter and exit(1); World installs clearbag's (mujoco_errors.hpp).
TEST(MujocoHandlers, FatalErrorThrowsAndWarningGoesToStderrWithoutALogFile) {
  install_mujoco_handlers();
  namespace fs = std::filesystem;
  const fs::path log = fs::current_path() / "MUJOCO_LOG.TXT";
  fs::remove(log);
  // A stack too small for one step: MuJoCo's stack-overflow error, from inside mj_step.
  char err[500] = "";
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  const std::string xml =
      "<mujoco><worldbody><body><freejoint/><geom size=\"0.1\"/></body></worldbody></mujoco>";
  ASSERT_EQ(mj_makeEmptyFileVFS(&vfs, "tiny.xml", static_cast<int>(xml.size())), 0);
  std::memcpy(vfs.filedata[mj_findFileVFS(&vfs, "tiny.xml")], xml.data(), xml.size());
  mjModel* m = mj_loadXML("tiny.xml", &vfs, err, sizeof(err));
  mj_deleteVFS(&vfs);
  ASSERT_NE(m, nullptr) << err;
  m->nstack = 20;  // after compiling: the compiler runs the model once and would fail itself
  mjData* d = mj_makeData(m);
  ASSERT_NE(d, nullptr);
  try {
    mj_step(m, d);
    ADD_FAILURE() << "mj_step with a 20-number stack did not fail";
  } catch (const MujocoError& e) {
    EXPECT_NE(std::string(e.what()).find("MuJoCo error: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Stack overflow"), std::string::npos) << e.what();
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  mju_warning("probe warning from the test");
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string errs = testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "") << "stdout carries the CLI's JSON";
  EXPECT_NE(errs.find("clearbag sim: MuJoCo warning: probe warning from the test"),
            std::string::npos)
      << errs;
  EXPECT_FALSE(fs::exists(log)) << log;
}

// The film's damping is one physical constant (BagParams::film_damping_n_s_m): every film slide
// joint has it from the model's construction on, through the settling and whatever the robot
// commands, and nothing else in the model has it.
TEST(SimWorld, FilmDampingIsOneConstantThroughSettlingAndCommands) {
  SimConfig c;
  c.bag = BagState::kFlat;
  c.seed = 3;
  c.bag_params.film_damping_n_s_m = 0.0007;
  World w(c);
  const mjModel* m = w.model();
  std::vector<int> film_dofs;
  for (int i = 0; i < m->nv; ++i) {
    const int body = m->dof_bodyid[i];
    const char* name = mj_id2name(m, mjOBJ_BODY, body);
    if (name && std::string(name).rfind("film_", 0) == 0) film_dofs.push_back(i);
  }
  ASSERT_EQ(film_dofs.size(), 3 * w.bag_layout().nodes.size());
  const std::vector<double> others(m->dof_damping, m->dof_damping + m->nv);
  int checked_steps = 0, wrong = 0;
  auto check = [&] {
    for (int i = 0; i < m->nv; ++i) {
      const bool film = std::find(film_dofs.begin(), film_dofs.end(), i) != film_dofs.end();
      if (film ? m->dof_damping[i] != 0.0007 : m->dof_damping[i] != others[i]) ++wrong;
    }
    ++checked_steps;
  };
  check();
  w.set_step_observer(check);
  ASSERT_TRUE(w.prepare()) << w.status().reason;
  JointVector qdot = JointVector::Zero();
  qdot[1] = 0.2;
  w.command_joint_velocity(qdot);
  w.command_gripper({0.0, 10.0});
  ASSERT_TRUE(w.step(400)) << w.status().reason;
  w.restore_state(w.save_state());
  check();
  EXPECT_GT(checked_steps, 1000);
  EXPECT_EQ(wrong, 0);
}

TEST(SimWorld, BallStaysInsideTheBagAcrossSeedsAndStates) {
  for (BagState state : {BagState::kFlat, BagState::kCrumpled}) {
    for (std::uint64_t seed : {1u, 2u}) {
      if (state == BagState::kFlat && seed == 2) continue;  // keep the suite short
      SimConfig c;
      c.bag = state;
      c.seed = seed;
      World w(c);
      ASSERT_TRUE(w.prepare()) << w.status().reason;
      EXPECT_TRUE(w.ball_inside_bag()) << to_string(state) << " seed " << seed;
      // The ball rests on the table inside, not above the top layer, and the film is on the table.
      EXPECT_NEAR(w.ball_position_W().z(), c.table_z_m + c.bag_params.ball_radius_m, 0.004);
      const auto h = w.film_heights();
      EXPECT_GT(h.min_m, 0.0);
      EXPECT_LT(h.median_m, 0.03);
      // A second of rest keeps it there and raises no warning.
      EXPECT_TRUE(w.step(500));
      EXPECT_TRUE(w.ball_inside_bag());
      expect_stable(w);
    }
  }
}

// The bag is sealed: a ball that got out (between film particles, which have no geometry between
// them) is a failure of the model and ends the episode as unstable, whatever its speed.
TEST(SimWorld, ABallThatLeavesTheBagEndsTheEpisodeAsUnstable) {
  SimConfig c;
  c.bag = BagState::kFlat;
  c.seed = 1;
  World w(c);
  ASSERT_TRUE(w.prepare()) << w.status().reason;
  ASSERT_TRUE(w.step(10)) << "a ball inside the bag is not flagged";
  const int j = mj_name2id(w.model(), mjOBJ_JOINT, "ball_free");
  ASSERT_GE(j, 0);
  // Beside the bag on the table, at rest: 40 cm along x_W from where it lay.
  w.data()->qpos[w.model()->jnt_qposadr[j]] += 0.4;
  for (int i = 0; i < 6; ++i) w.data()->qvel[w.model()->jnt_dofadr[j] + i] = 0;
  mj_forward(w.model(), w.data());
  EXPECT_FALSE(w.step(1));
  EXPECT_TRUE(w.status().unstable);
  EXPECT_NE(w.status().reason.find("the ball left the bag"), std::string::npos)
      << w.status().reason;
  EXPECT_NE(w.status().reason.find("seed 1"), std::string::npos) << w.status().reason;
}

TEST(SimWorld, SameSeedGivesTheSameStateAndOtherSeedsDiffer) {
  SimConfig c;
  c.bag = BagState::kFlat;
  c.seed = 5;
  World a(c), b(c);
  ASSERT_TRUE(a.prepare());
  ASSERT_TRUE(b.prepare());
  const auto sa = a.save_state(), sb = b.save_state();
  ASSERT_EQ(sa.qpos.size(), sb.qpos.size());
  for (std::size_t i = 0; i < sa.qpos.size(); ++i)
    ASSERT_EQ(sa.qpos[i], sb.qpos[i]) << "qpos " << i;
  c.seed = 6;
  World other(c);
  ASSERT_TRUE(other.prepare());
  EXPECT_GT((other.ball_position_W() - a.ball_position_W()).norm(), 1e-3);
}

// SimConfig::episode_timestep_s and solver_tolerance change only the episode: the state settles
// with the MJCF's 1 ms step and MuJoCo's default tolerance (so the cached state is the same file,
// and the same bits), and the episode then steps with the episode's numerics.
TEST(SimWorld, EpisodeNumericsApplyAfterPrepareAndLeaveTheSettledStateAsItIs) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "clearbag_episode_numerics_test";
  std::filesystem::remove_all(dir);
  SimConfig c;
  c.bag = BagState::kFlat;
  c.seed = 4;
  c.episode_timestep_s = 0;  // the episode at the settling step (the default is 1.25 ms)
  World base(c);
  ASSERT_TRUE(base.prepare(dir.string()));
  EXPECT_GT(base.last_prepare_wall_s(), 0.0);  // settled afresh, written to the cache
  EXPECT_EQ(base.timestep_s(), c.timestep_s);
  SimConfig e = c;
  e.episode_timestep_s = 0.005 / 3;
  e.solver_tolerance = 1e-6;
  World fresh(e);  // settles itself, without the cache
  EXPECT_EQ(fresh.timestep_s(), e.episode_timestep_s);
  ASSERT_TRUE(fresh.prepare());
  EXPECT_EQ(fresh.timestep_s(), e.episode_timestep_s);
  EXPECT_EQ(fresh.model()->opt.tolerance, 1e-6);
  EXPECT_EQ(fresh.model()->opt.iterations, c.solver_iterations);
  World cached(e);
  ASSERT_TRUE(cached.prepare(dir.string()));
  EXPECT_EQ(cached.last_prepare_wall_s(), 0.0)
      << "the episode's numerics must not rename the cached state";
  EXPECT_EQ(cached.timestep_s(), e.episode_timestep_s);
  const auto sb = base.save_state(), sf = fresh.save_state(), sc = cached.save_state();
  ASSERT_EQ(sb.qpos.size(), sf.qpos.size());
  for (std::size_t i = 0; i < sb.qpos.size(); ++i) {
    ASSERT_EQ(sb.qpos[i], sf.qpos[i]) << "qpos " << i;
    ASSERT_EQ(sb.qpos[i], sc.qpos[i]) << "qpos " << i;
  }
  // The episode steps 5/3 ms at a time; the robot's 5 ms control cycle is 3 steps.
  const double t0 = cached.time_s();
  ASSERT_TRUE(cached.step(3));
  EXPECT_NEAR(cached.time_s() - t0, 0.005, 1e-12);
  MujocoRobot robot(cached, 0.005);
  EXPECT_NEAR(robot.control_period_s(), 0.005, 1e-12);
  std::filesystem::remove_all(dir);
}

TEST(SimWorld, RestoredStateStepsExactlyLikeTheOriginal) {
  SimConfig c;
  c.bag = BagState::kFlat;
  c.seed = 3;
  World w(c);
  ASSERT_TRUE(w.prepare());
  const std::string path =
      (std::filesystem::temp_directory_path() / "clearbag_state_test.state").string();
  w.save_state().save(path);
  JointVector v;
  v << 0.1, -0.1, 0.05, 0.1, 0, 0.2, -0.3;
  w.command_joint_velocity(v);
  w.command_gripper({0.01, 10});
  ASSERT_TRUE(w.step(200));
  const auto after = w.save_state();
  w.restore_state(SimState::load(path));
  w.command_joint_velocity(v);
  w.command_gripper({0.01, 10});
  ASSERT_TRUE(w.step(200));
  const auto again = w.save_state();
  for (std::size_t i = 0; i < after.qpos.size(); ++i) ASSERT_EQ(after.qpos[i], again.qpos[i]) << i;
  std::remove(path.c_str());
  EXPECT_THROW(SimState::load(path), InputError);
}

// The settled-state cache is shared by sweep workers and by sweeps: a state file is written whole
// (beside the target, then renamed) and a truncated one is settled again, not trusted.
TEST(SimWorld, CachedStateIsWrittenWholeAndATruncatedOneIsSettledAgain) {
  namespace fs = std::filesystem;
  const fs::path dir = clearbag::test::temp_dir("cache_test");
  SimConfig c;
  c.bag = BagState::kFlat;
  c.seed = 5;
  World first(c);
  ASSERT_TRUE(first.prepare(dir.string()));
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
  ASSERT_EQ(files.size(), 1u) << "a temporary file was left beside the state";
  EXPECT_EQ(files[0].extension().string(), ".state");
  const auto size = fs::file_size(files[0]);
  const SimState settled = first.save_state();

  fs::resize_file(files[0], size / 2);  // what a writer killed mid-write would have left
  World second(c);
  ASSERT_TRUE(second.prepare(dir.string()));
  EXPECT_GT(second.last_prepare_wall_s(), 0.0)
      << "the truncated file was loaded instead of settled again";
  EXPECT_EQ(fs::file_size(files[0]), size);
  const SimState again = second.save_state();
  ASSERT_EQ(settled.qpos.size(), again.qpos.size());
  for (std::size_t i = 0; i < settled.qpos.size(); ++i)
    ASSERT_EQ(settled.qpos[i], again.qpos[i]) << i;

  EXPECT_THROW(settled.save((dir / "no_such_folder" / "x.state").string()), InputError);
  fs::remove_all(dir);
}

// Worlds and solve_ik take their mjData from a pool of spares (mj_makeData of this model's ~250 MB
// buffer costs ~1.5 s): a recycled data must be as fresh as a new one, whatever its last user left.
TEST(SimWorld, RecycledDataIsAsFreshAsANewOne) {
  SimConfig c;
  c.seed = 4;
  JointVector v;
  v << 0.1, -0.1, 0.05, 0.1, 0, 0.2, -0.3;
  auto run = [&](bool dirty) {
    World w(c);
    EXPECT_FALSE(w.status().unstable);
    w.command_joint_velocity(v);
    w.command_gripper({0.01, 10});
    EXPECT_TRUE(w.step(300));
    const SimState s = w.save_state();
    if (dirty) {  // what a failed trial leaves behind: a MuJoCo warning, odd velocities, contacts
      w.data()->warning[mjWARN_BADQACC].number = 3;
      for (int i = 0; i < w.model()->nv; ++i) w.data()->qvel[i] = 50.0;
    }
    return s;
  };
  const SimState first = run(true),
                 second = run(false);  // the second World reuses the first's data
  ASSERT_EQ(first.qpos.size(), second.qpos.size());
  for (std::size_t i = 0; i < first.qpos.size(); ++i)
    ASSERT_EQ(first.qpos[i], second.qpos[i]) << "qpos " << i;
  for (std::size_t i = 0; i < first.qvel.size(); ++i)
    ASSERT_EQ(first.qvel[i], second.qvel[i]) << "qvel " << i;

  // Scratch data: dirtied and given back, it comes back byte for byte like mj_makeData's.
  const World w(c);
  mjData* fresh = mj_makeData(w.model());
  for (int round = 0; round < 2; ++round) {
    World::ScratchData d = w.scratch_data();
    ASSERT_EQ(d->nbuffer, fresh->nbuffer);
    EXPECT_EQ(std::memcmp(d->buffer, fresh->buffer, fresh->nbuffer), 0) << "round " << round;
    EXPECT_EQ(d->time, 0.0);
    EXPECT_EQ(d->ncon, 0);
    EXPECT_EQ(d->warning[mjWARN_BADQACC].number, 0);
    d->time = 7.0;
    d->ncon = 5;
    d->warning[mjWARN_BADQACC].number = 2;
    for (int i = 0; i < w.model()->nq; ++i) d->qpos[i] = 1.0;
  }
  mj_deleteData(fresh);
}

// Profiling (World::set_step_profiling) counts what MuJoCo computed and leaves the stepping alone.
TEST(SimWorld, StepProfilingCountsWithoutChangingTheSteps) {
  SimConfig c;
  c.seed = 4;
  JointVector v;
  v << 0.1, -0.1, 0.05, 0.1, 0, 0.2, -0.3;
  auto run = [&](bool profile, StepStats* stats) {
    World w(c);
    if (profile) w.set_step_profiling(true);
    int observed = 0;
    w.set_step_observer([&] { ++observed; });
    w.command_joint_velocity(v);
    w.command_gripper({0.01, 10});
    EXPECT_TRUE(w.step(300));
    EXPECT_EQ(observed, 300);
    if (stats) {
      *stats = w.take_step_stats();
      EXPECT_EQ(w.take_step_stats().steps, 0) << "taking resets the counters";
    }
    return w.save_state();
  };
  StepStats st;
  const SimState plain = run(false, nullptr), profiled = run(true, &st);
  for (std::size_t i = 0; i < plain.qpos.size(); ++i)
    ASSERT_EQ(plain.qpos[i], profiled.qpos[i]) << "qpos " << i;
  EXPECT_EQ(st.steps, 300);
  EXPECT_GT(st.ncon, 0);  // the film lies on the table
  EXPECT_GE(st.nefc, st.ncon);
  EXPECT_GT(st.solver_iter, 0);
  EXPECT_LE(st.max_solver_iter, c.solver_iterations);
  EXPECT_GT(st.timer_s[mjTIMER_CONSTRAINT], 0.0);
  EXPECT_GT(st.timer_s[mjTIMER_POS_COLLISION], 0.0);
  EXPECT_GE(st.step_s, st.timer_s[mjTIMER_CONSTRAINT] + st.timer_s[mjTIMER_POS_COLLISION]);
}

// MuJoCo's timer callback is process-wide: set while any World profiles, cleared after the last.
TEST(SimWorld, MujocoTimerCallbackIsSetOnlyWhileAWorldProfiles) {
  SimConfig c;
  c.seed = 4;
  EXPECT_EQ(mjcb_time, nullptr) << "no World profiles yet";
  {
    World a(c), b(c);
    a.set_step_profiling(true);
    b.set_step_profiling(true);
    EXPECT_NE(mjcb_time, nullptr);
    a.set_step_profiling(false);
    a.set_step_profiling(false);  // twice: counted once
    EXPECT_NE(mjcb_time, nullptr) << "b still profiles";
  }
  EXPECT_EQ(mjcb_time, nullptr) << "cleared when the last profiling World is destroyed";
}

TEST(MujocoRobot, FollowsVelocityCommandsAndRejectsBadOnes) {
  World& w = shared_world();
  w.set_arm_configuration(w.robot().q_neutral);
  MujocoRobot robot(w, 0.005);
  EXPECT_NEAR(robot.control_period_s(), 0.005, 1e-12);
  JointVector v = JointVector::Zero();
  v[0] = 0.2;
  const double q0 = robot.read_state().q_rad[0];
  for (int i = 0; i < 100; ++i) {  // 0.5 s
    robot.command_joint_velocity(v);
    ASSERT_TRUE(robot.wait_for_next_cycle());
  }
  EXPECT_NEAR(robot.read_state().q_rad[0] - q0, 0.1, 0.01);
  EXPECT_NEAR(robot.read_state().qdot_rad_s[0], 0.2, 0.01);
  // NaN and over-limit commands: NaN -> 0, too fast -> clamped to the Sawyer's limit.
  v.setConstant(std::nan(""));
  v[1] = 100.0;
  robot.command_joint_velocity(v);
  double fastest = 0;
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(robot.wait_for_next_cycle());
    fastest = std::max(fastest, robot.read_state().qdot_rad_s[1]);
  }
  const auto s = robot.read_state();
  EXPECT_NEAR(s.qdot_rad_s[0], 0.0, 0.15)
      << "NaN commands stop the joint (up to the coupling from j1)";
  EXPECT_LE(fastest, w.robot().velocity_limits()[1] + 0.05)
      << "never faster than the Sawyer's limit";
  EXPECT_GT(fastest, 0.3 * w.robot().velocity_limits()[1]);
  expect_stable(w);
}

TEST(SimGrasp, ScriptedPinchOnARaisedCreaseLiftsTheBag) {
  SimConfig c;
  c.bag = BagState::kCrumpled;
  c.tips = TipMaterial::kRubber;
  c.seed = 0;
  World w(c);
  ASSERT_TRUE(w.prepare());
  std::mt19937_64 rng(1);
  const auto g = choose_spot(w, PinchSpot::kCrease, rng);
  ASSERT_TRUE(g) << "seed 0 has a crease";
  EXPECT_EQ(w.classify_point(g->p_WG), SpotLabel::kCrease);
  const auto r = run_scripted_pinch(w, *g);
  EXPECT_EQ(r.outcome, GraspOutcome::kSuccess) << to_string(r.outcome) << " " << r.unstable_reason;
  EXPECT_GT(r.lifted_fraction, 0.5);
  // Caught as the faces closed, before the lift (over the ball it can come late: PinchResult).
  EXPECT_TRUE(r.caught_at_close);
  EXPECT_GT(r.decided_after_s, 0.0);
  EXPECT_LT(r.decided_after_s, r.sim_s - PinchScript{}.lift_duration_s);
  // The bag (20 cm long) hangs from the pinch at the lift pose (0.5 m up); the ball sits in its
  // lower part.
  EXPECT_GT(w.ball_position_W().z() - c.table_z_m, 0.05) << "the lifted bag carries the ball";
}

// The model's contact exclusions (body pairs whose geoms cannot meet by their bits) prune MuJoCo's
// collision work without changing it: the same pinch (rubber on a crease: soles on tiles, drag
// fold, capture, lift) with them and with them switched off in the compiled model (nexclude 0)
// gives the same contacts at every step and the same state bit for bit, and no contact of the
// unpruned world ever joins two bodies that the pruned model excludes.
TEST(SimWorld, CollisionPruningIsExactAndExcludedPairsNeverTouch) {
  SimConfig pruned;
  pruned.bag = BagState::kCrumpled;
  pruned.tips = TipMaterial::kRubber;
  pruned.seed = 0;
  World a(pruned), b(pruned);
  b.mutable_model()->nexclude = 0;  // MuJoCo's collision reads the exclusions from the model
  const mjModel* ma = a.model();
  const mjModel* mb = b.model();
  ASSERT_GT(ma->nexclude, 1000);
  ASSERT_EQ(mb->nexclude, 0);
  ASSERT_EQ(ma->ngeom, mb->ngeom);
  for (int g = 0; g < ma->ngeom; ++g) {  // same geoms, same ids
    ASSERT_EQ(ma->geom_type[g], mb->geom_type[g]) << g;
    ASSERT_EQ(ma->geom_size[3 * g], mb->geom_size[3 * g]) << g;
    ASSERT_EQ(ma->geom_contype[g], mb->geom_contype[g]) << g;
  }
  std::set<std::pair<int, int>> excluded;  // body pairs of the pruned model
  for (int e = 0; e < ma->nexclude; ++e) {
    const int sig = ma->exclude_signature[e];
    const int b1 = (sig >> 16) - 1, b2 = (sig & 0xFFFF) - 1;
    excluded.insert({std::min(b1, b2), std::max(b1, b2)});
  }
  const int sole_l = mj_name2id(ma, mjOBJ_GEOM, "sole_l"),
            sole_r = mj_name2id(ma, mjOBJ_GEOM, "sole_r");
  // Per step: a hash of the contact list (geoms and distance bits).
  auto contact_hash = [](const mjData* d) {
    std::size_t h = static_cast<std::size_t>(d->ncon);
    for (int c = 0; c < d->ncon; ++c) {
      std::uint64_t dist = 0;
      std::memcpy(&dist, &d->contact[c].dist, sizeof dist);
      h = h * 1000003u ^
          (static_cast<std::size_t>(d->contact[c].geom1) * 7919u + d->contact[c].geom2) ^ dist;
    }
    return h;
  };
  std::vector<std::size_t> hash_a, hash_b;
  int touching_excluded = 0, sole_tile_contacts = 0;
  a.set_step_observer([&] { hash_a.push_back(contact_hash(a.data())); });
  b.set_step_observer([&] {
    const mjData* d = b.data();
    hash_b.push_back(contact_hash(d));
    for (int c = 0; c < d->ncon; ++c) {
      const int g1 = d->contact[c].geom1, g2 = d->contact[c].geom2;
      if (g1 == sole_l || g1 == sole_r || g2 == sole_l || g2 == sole_r) ++sole_tile_contacts;
      const int b1 = ma->geom_bodyid[g1],
                b2 = ma->geom_bodyid[g2];  // the bodies in the pruned model
      if (excluded.count({std::min(b1, b2), std::max(b1, b2)})) ++touching_excluded;
    }
  });
  ASSERT_TRUE(a.prepare());
  ASSERT_TRUE(b.prepare());
  std::mt19937_64 rng_a(1), rng_b(1);
  const auto ga = choose_spot(a, PinchSpot::kCrease, rng_a),
             gb = choose_spot(b, PinchSpot::kCrease, rng_b);
  ASSERT_TRUE(ga && gb);
  ASSERT_EQ(ga->p_WG, gb->p_WG);
  PinchScript script;
  script.lift_duration_s = 2.0;  // shorter than the executor's: the test is about contacts
  script.hold_time_s = 0.5;
  const auto ra = run_scripted_pinch(a, *ga, script), rb = run_scripted_pinch(b, *gb, script);
  EXPECT_EQ(ra.outcome, rb.outcome);
  EXPECT_EQ(ra.n_caught, rb.n_caught);
  EXPECT_GT(ra.n_caught, 0) << "the pinch caught film: the soles met tiles";
  EXPECT_GT(sole_tile_contacts, 0);
  EXPECT_EQ(touching_excluded, 0);
  ASSERT_EQ(hash_a.size(), hash_b.size());
  ASSERT_GT(hash_a.size(), 5000u) << "settling and the pinch";
  for (std::size_t i = 0; i < hash_a.size(); ++i)
    ASSERT_EQ(hash_a[i], hash_b[i]) << "contacts differ at step " << i;
  const SimState sa = a.save_state(), sb = b.save_state();
  for (std::size_t i = 0; i < sa.qpos.size(); ++i)
    ASSERT_EQ(sa.qpos[i], sb.qpos[i]) << "qpos " << i;
  for (std::size_t i = 0; i < sa.qvel.size(); ++i)
    ASSERT_EQ(sa.qvel[i], sb.qvel[i]) << "qvel " << i;
  expect_stable(a);
}

TEST(SimGrasp, ScriptedPinchBesideTheBagCatchesNothing) {
  SimConfig c;
  c.bag = BagState::kFlat;
  c.seed = 0;
  World w(c);
  ASSERT_TRUE(w.prepare());
  GraspPose g;
  g.p_WG = w.X_WO().translation() + Eigen::Vector3d(0.0, 0.0, 0.0);
  // 3.5 cm beyond the bag's half-diagonal, whatever its size (17 cm for the 18 x 20 cm bag).
  g.p_WG.x() += 0.5 * std::hypot(c.bag_params.size_x_m, c.bag_params.size_y_m) + 0.035;
  g.p_WG.z() = -0.015;
  ASSERT_EQ(w.classify_point(g.p_WG), SpotLabel::kOffBag);
  PinchScript script;
  script.hold_time_s = 0.3;
  const auto r = run_scripted_pinch(w, g, script);
  EXPECT_EQ(r.outcome, GraspOutcome::kSlippedClosing) << to_string(r.outcome);
  EXPECT_EQ(r.n_caught, 0);
  EXPECT_LT(r.lifted_fraction, 0.05);
}

}  // namespace
}  // namespace clearbag::sim

namespace clearbag::sim {
namespace {

// Puts film particle k at bag-frame (x, y) of a bag centred at the nominal pose, yaw 0, at
// height z above the table.
void place_particle(World& w, int k, double x, double y, double z) {
  const mjModel* m = w.model();
  const int j = mj_name2id(m, mjOBJ_JOINT, ("film_" + std::to_string(k) + "_x").c_str());
  const int b = mj_name2id(m, mjOBJ_BODY, ("film_" + std::to_string(k)).c_str());
  const double p[3] = {kBagCentreX + x, kBagCentreY + y, w.config().table_z_m + z};
  for (int c = 0; c < 3; ++c) w.data()->qpos[m->jnt_qposadr[j] + c] = p[c] - m->body_pos[3 * b + c];
}

// The paper's task is to pick up the bag with the ball inside: held by caught film or by the ball
// pinched through the film, a lifted bag is a success; the ball up without the bag is not.
TEST(SimGroundTruth, BagLiftedByCaughtFilmOrByTheBallIsASuccess) {
  auto outcome = [](bool film, bool lifted, bool ball, int n_caught, bool unstable = false) {
    HeldState s;
    s.film_caught = film;
    s.bag_lifted = lifted;
    s.ball_up = ball;
    s.n_caught = n_caught;
    s.unstable = unstable;
    return to_string(classify_outcome(s));
  };
  EXPECT_EQ(outcome(true, true, false, 3), "success");
  EXPECT_EQ(outcome(false, true, true, 0), "success");  // the ball through the film lifts the bag
  EXPECT_EQ(outcome(true, true, true, 2), "success");
  EXPECT_EQ(outcome(false, false, true, 0), "ball_only");  // the ball up, the bag left down
  EXPECT_EQ(outcome(false, false, true, 4), "ball_only");
  EXPECT_EQ(outcome(true, false, false, 2), "slipped_lifting");  // caught, but the bag is not up
  EXPECT_EQ(outcome(false, false, false, 2), "slipped_lifting");
  EXPECT_EQ(outcome(false, false, false, 0), "slipped_closing");
  // Film up with nothing in the pads (draped over a finger) is no grasp.
  EXPECT_EQ(outcome(false, true, false, 0), "slipped_closing");
  EXPECT_EQ(outcome(true, true, true, 3, /*unstable=*/true), "unstable");
}

TEST(SimGroundTruth, FilmFoldedOverTheSealIsStillOnTheBag) {
  // A hand-made state: the bag flat at its nominal pose, then the strip beyond x = +5 cm (two
  // columns of particles, the seal included) folded back over the bag about x = +4 cm. The seal
  // ring now crosses itself; film still covers the point at x = +2.5 cm (three layers there).
  // The geometry below is drawn for an 18 x 20 cm bag of 10 x 11 particles (2 cm pitch).
  SimConfig c;
  c.bag_params.size_x_m = 0.18;
  c.bag_params.size_y_m = 0.20;
  c.bag_params.nodes_x = 10;
  c.bag_params.nodes_y = 11;
  c.bag_params.mass_kg = 0.0045;
  World w(c);
  const auto& bag = w.bag_layout();
  const double r = c.bag_params.particle_radius_m;
  for (std::size_t k = 0; k < bag.nodes.size(); ++k) {
    const auto& n = bag.nodes[k];
    const double z = n.layer == FilmLayer::kTop ? 3 * r : r;
    place_particle(w, static_cast<int>(k), n.x_m, n.y_m, z);
  }
  const Eigen::Vector3d O(kBagCentreX, kBagCentreY, -0.015);
  const Eigen::Vector3d p_covered = O + Eigen::Vector3d(0.025, 0.05, 0);
  const Eigen::Vector3d p_uncovered = O + Eigen::Vector3d(0.075, 0.05, 0);
  ASSERT_EQ(w.classify_point(p_covered), SpotLabel::kFlat) << "before the fold";
  ASSERT_EQ(w.classify_point(O + Eigen::Vector3d(0.12, 0.05, 0)), SpotLabel::kOffBag);
  for (std::size_t k = 0; k < bag.nodes.size(); ++k) {
    const auto& n = bag.nodes[k];
    if (n.x_m <= 0.05 + 1e-9) continue;
    place_particle(w, static_cast<int>(k), 0.08 - n.x_m, n.y_m,
                   (n.layer == FilmLayer::kTop ? 3 : 5) * r);
  }
  // The independent reference: the unfolded part of the bottom layer alone spans x in [-9, +5] cm.
  EXPECT_TRUE(w.on_bag(p_covered));
  EXPECT_EQ(w.classify_point(p_covered), SpotLabel::kFlat)
      << to_string(w.classify_point(p_covered));
  EXPECT_FALSE(w.on_bag(p_uncovered)) << "the folded strip left this part of the table bare";
  EXPECT_EQ(w.classify_point(p_uncovered), SpotLabel::kOffBag);
  // Near the folded seal (now at x = -1 cm) it is the edge.
  EXPECT_EQ(w.classify_point(O + Eigen::Vector3d(-0.005, 0.03, 0)), SpotLabel::kEdge);
}

}  // namespace
}  // namespace clearbag::sim

// The seal-ring distance (World::classify_point's edge test, `lab choices`) against hand values
// on a 2 x 1 rectangle: inside, outside beside an edge, outside past a corner, on the closing edge.
TEST(SimGroundTruth, DistanceToAClosedPolylineMeasuresToTheNearestEdgeIncludingTheClosingOne) {
  const std::vector<Eigen::Vector2d> ring{{0, 0}, {2, 0}, {2, 1}, {0, 1}};
  EXPECT_NEAR(clearbag::sim::distance_to_closed_polyline(ring, {1.0, 0.4}), 0.4, 1e-12);
  EXPECT_NEAR(clearbag::sim::distance_to_closed_polyline(ring, {1.0, 1.5}), 0.5, 1e-12);
  EXPECT_NEAR(clearbag::sim::distance_to_closed_polyline(ring, {3.0, 2.0}), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(clearbag::sim::distance_to_closed_polyline(ring, {-0.25, 0.5}), 0.25,
              1e-12);  // edge (0,1)-(0,0)
  EXPECT_GT(clearbag::sim::distance_to_closed_polyline({}, {0.0, 0.0}), 1e8);
}
