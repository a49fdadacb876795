// The parameter loaders (one CLEARBAG_READ_PARAMS list per struct) against a real parameter
// server, and the lock-step additions to the conversions.
#include <gtest/gtest.h>

#include <cstdio>

#include "clearbag/core/errors.hpp"
#include "clearbag/ros/conversions.hpp"
#include "clearbag/ros/ros_config.hpp"
#include "common/test_util.hpp"
#include "ros_graph.hpp"

namespace cr = clearbag::ros;

TEST(RosConfig, LoadersReadEveryListedFieldByItsOwnNameAndNameAWrongType) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  ::ros::NodeHandle nh("/cfgtest_control");
  nh.setParam("behaviour", std::string("home"));
  nh.setParam("reachability/min_cluster_size", 3);
  nh.setParam("reachability/enabled", false);
  nh.setParam("max_perceive_s", 4.0);
  nh.setParam("denoiser/window_s", 3.5);
  nh.setParam("denoiser/early_min_count", 7);
  nh.setParam("executor/hold_s", 1.25);
  nh.setParam("executor/lift_position_m", std::vector<double>{0.5, 0.1, 0.4});
  nh.setParam("robot/rate_hz", 200.0);
  nh.setParam("robot/guard/stop_hold_s", 0.15);
  nh.setParam("robot/intera_gripper/max_position_m", 0.04);
  const cr::ControlNodeConfig c = cr::load_control_node_config(nh);
  EXPECT_EQ(c.behaviour, "home");
  EXPECT_EQ(c.reachability.min_cluster_size, 3);
  EXPECT_FALSE(c.reachability.enabled);
  EXPECT_EQ(c.max_perceive_s, 4.0);
  EXPECT_EQ(c.pipeline_config().reachability.min_cluster_size,
            3);  // the pipeline gets what was read
  EXPECT_EQ(c.pipeline_config().max_perceive_s, 4.0);
  EXPECT_EQ(c.denoiser.window_s, 3.5);
  EXPECT_EQ(c.denoiser.early_min_count, 7);
  EXPECT_EQ(c.executor.hold_s, 1.25);
  EXPECT_EQ(c.executor.lift_position_m, Eigen::Vector3d(0.5, 0.1, 0.4));
  EXPECT_EQ(c.robot.rate_hz, 200.0);
  EXPECT_EQ(c.robot.guard.stop_hold_s, 0.15);
  EXPECT_EQ(c.robot.intera_gripper.max_position_m, 0.04);
  EXPECT_EQ(c.denoiser.max_count,
            cr::ControlNodeConfig().denoiser.max_count);  // unset: the default
  nh.setParam("denoiser/max_count", std::string("many"));
  {
    const std::string msg = clearbag::test::config_error([&] { cr::load_control_node_config(nh); });
    EXPECT_NE(msg.find("/cfgtest_control/denoiser/max_count"), std::string::npos)
        << "no ConfigError naming it: " << msg;
  }
  nh.deleteParam("denoiser/max_count");
  nh.setParam("reachability/min_cluster_size", 0);
  {
    const std::string msg = clearbag::test::config_error([&] { cr::load_control_node_config(nh); });
    EXPECT_NE(msg.find("min_cluster_size"), std::string::npos)
        << "no ConfigError naming it: " << msg;
  }
}

TEST(RosConfig, CameraPoseAsTextKeepsAll17DigitsAndLockstepForcesExactPairing) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  ::ros::NodeHandle nh("/cfgtest_vision");
  const double y = -0.13900047716317129, z = 0.37471115621232254;
  char text[96];
  std::snprintf(text, sizeof text, "[0.545,%.17g,%.17g]", y,
                z);  // as a command line _name:=[...] arrives
  nh.setParam("camera_model/camera_eye_W", std::string(text));
  nh.setParam("lockstep", true);
  const cr::VisionNodeConfig c = cr::load_vision_node_config(nh);
  EXPECT_EQ(c.camera_model.camera_eye_W, Eigen::Vector3d(0.545, y, z));  // bit for bit
  EXPECT_TRUE(c.lockstep);
  EXPECT_EQ(c.camera.sync, "exact");
  EXPECT_TRUE(
      c.camera.wait_for_info);  // a first frame never overtakes its camera_info in lock-step
  nh.setParam("lockstep", false);
  const cr::VisionNodeConfig robot = cr::load_vision_node_config(nh);
  EXPECT_FALSE(robot.camera.wait_for_info);  // the real robot's camera adapter is unchanged
  EXPECT_EQ(robot.camera.sync, "approximate");
  nh.setParam("camera_model/camera_eye_W", std::string("[0.5, x, 0.3]"));
  EXPECT_THROW(cr::load_vision_node_config(nh), clearbag::ConfigError);
  nh.setParam("camera_model/camera_eye_W", std::string("[0.5, 0.3]"));
  EXPECT_THROW(cr::load_vision_node_config(nh), clearbag::ConfigError);
}

TEST(RosConversions, ProposalsCarryTheFramesExactStampOnlyWhenItIsTheHeaders) {
  clearbag::PlanResult r;
  clearbag::GraspProposal p;
  p.uv_px = {10, 20};
  p.pose = clearbag::GraspPose{{0.5, 0.1, -0.015}, 1.0};
  r.proposals.push_back(p);
  const double t = 10.034999999999878;  // a sum of 1 ms physics steps: not a whole nanosecond
  auto msg = cr::proposals_to_message(r, "classical", t, "base", "camera");
  EXPECT_NE(msg.header.stamp.toSec(), t);
  auto back = cr::proposals_from_message(msg);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].stamp_s, t);
  msg.frame_stamp_s = t + 0.5;  // a stamp from elsewhere: the header wins
  back = cr::proposals_from_message(msg);
  EXPECT_EQ(back[0].stamp_s, msg.header.stamp.toSec());
  msg.frame_stamp_s = std::nan("");
  back = cr::proposals_from_message(msg);
  EXPECT_EQ(back[0].stamp_s, msg.header.stamp.toSec());
}

// The camera model's pose sources and the paper preset's keys, read from the parameter server.
TEST(RosConfig, CameraPoseComesFromRpyOrTheCalibrationFileAndAMissingFileIsNamed) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  ::ros::NodeHandle nh("/cfgtest_camera_pose");
  nh.setParam("camera_model/model", std::string("pinhole"));
  nh.setParam("camera_model/pose_source", std::string("X_WC"));
  nh.setParam("camera_model/p_WC", std::vector<double>{0.5, 0.1, 0.7});
  nh.setParam("camera_model/rpy_WC", std::vector<double>{3.0, 0.1, -0.4});
  nh.setParam("camera_model/centre_px", std::vector<double>{600.0, 350.0});
  cr::VisionNodeConfig c = cr::load_vision_node_config(nh);
  EXPECT_EQ(c.camera_model.centre_px, Eigen::Vector2d(600.0, 350.0));
  const auto X = c.camera_model.configured_X_WC();
  ASSERT_TRUE(X);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  EXPECT_LT((X->linear() - R).norm(), 1e-12);
  EXPECT_EQ(X->translation(), Eigen::Vector3d(0.5, 0.1, 0.7));
  nh.setParam("camera_model/pose_source", std::string("file"));
  nh.setParam("camera_model/pose_file", std::string("/nonexistent/camera_pose.json"));
  const std::string msg = clearbag::test::config_error([&] { cr::load_vision_node_config(nh); });
  EXPECT_NE(msg.find("/nonexistent/camera_pose.json"), std::string::npos) << msg;
  nh.setParam("camera_model/pose_source", std::string("guess"));
  EXPECT_THROW(cr::load_vision_node_config(nh), clearbag::ConfigError);
}

TEST(RosConfig, TheCellComesFromTheSharedNamespaceThenTheNodesOwnAndSetsTheExecutor) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  ::ros::NodeHandle shared("/clearbag_cell");
  shared.setParam("preset", std::string("paper"));
  shared.setParam("tool_length_m", 0.12);
  struct Clean {
    ~Clean() { ::ros::param::del("/clearbag_cell"); }
  } clean;
  ::ros::NodeHandle nh("/cfgtest_cell");
  cr::ControlNodeConfig c = cr::load_control_node_config(nh);
  const auto paper = clearbag::control::robot_cell_preset("paper", 0.12);
  EXPECT_EQ(c.cell.tool_length_m, 0.12);
  EXPECT_EQ(c.cell.grasp_z_m, paper.grasp_z_m);
  EXPECT_EQ(c.executor.lift_position_m, paper.lift_p_WE);  // the flange at (0.6, 0.2, 0.5)
  EXPECT_EQ(c.executor.controller.floor_z_m, paper.floor_z_m);
  // The vision node maps pixels onto the cell's grasp plane (unless camera_model/grasp_z_m is set).
  EXPECT_EQ(cr::load_vision_node_config(nh).camera_model.grasp_z_m, paper.grasp_z_m);
  nh.setParam("cell/table_z_m", -0.2);  // the node's own parameter overrides one field
  c = cr::load_control_node_config(nh);
  EXPECT_EQ(c.cell.table_z_m, -0.2);
  EXPECT_EQ(c.cell.grasp_z_m, paper.grasp_z_m);
  nh.setParam("cell/floor_z_m", 0.5);  // above the grasp plane
  const std::string msg = clearbag::test::config_error([&] { cr::load_control_node_config(nh); });
  EXPECT_NE(msg.find("floor_z_m"), std::string::npos) << msg;
  EXPECT_EQ(cr::ControlNodeConfig().robot.guard.velocity_scale, 0.3);  // bring-up speed by default
}
