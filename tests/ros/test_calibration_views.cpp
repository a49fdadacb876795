// The calibration views on the Sawyer stand-in (clearbag_sim_node, kinematic world, synthetic
// camera): clearbag_control_node with behaviour calibration_views drives the arm through a pose
// list through the command guard and the safety latch, and writes the folder `clearbag calibrate
// hand-eye --folder` reads.
#include <std_msgs/Bool.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "clearbag/control/kinematics.hpp"
#include "clearbag/core/robot_description.hpp"
#include "common/test_util.hpp"
#include "control_watch.hpp"
#include "ros_graph.hpp"

namespace rt = clearbag::rostest;
namespace fs = std::filesystem;
using clearbag::JointVector;
using nlohmann::json;

namespace {
using Watch = rt::ControlWatch;

const clearbag::RobotDescription kSawyer = clearbag::sawyer_description();

// Three poses near q_neutral (where the stand-in starts), each a few tenths of a radian apart.
std::vector<JointVector> near_poses() {
  std::vector<JointVector> poses(3, kSawyer.q_neutral);
  poses[0][0] += 0.15;
  poses[1][0] -= 0.10;
  poses[1][5] += 0.15;
  poses[2][6] -= 0.20;
  poses[2][4] += 0.10;
  return poses;
}

void write_poses(const fs::path& file, const std::vector<JointVector>& poses) {
  json j;
  for (const JointVector& q : poses)
    j["poses"].push_back({{"q_rad", std::vector<double>(q.data(), q.data() + 7)}});
  std::ofstream(file) << j.dump(2);
}

std::vector<std::string> control_args(const fs::path& poses, const fs::path& out) {
  return {"_behaviour:=calibration_views",
          "_calibration_views/pose_file:=" + poses.string(),
          "_calibration_views/output_dir:=" + out.string(),
          "_calibration_views/speed_ratio:=0.3",
          "_calibration_views/gain_1_s:=3.0",
          "_calibration_views/settle_s:=0.3",
          "_robot/guard/joint_state_timeout_s:=0.5",
          "_exit_when_stopped:=false"};
}

rt::Child& start_stand_in(rt::RosGraph* graph) {
  return graph->start_node("clearbag_sim_node",
                           {"_width_px:=640", "_height_px:=360", "_camera_rate_hz:=15"});
}

json read_views(const fs::path& dir) {
  std::ifstream in(dir / "views.json");
  return json::parse(in, nullptr, false);
}

// Every view of `poses` is in dir: its image a readable 640x360 frame, its joint angles at the
// pose, its flange pose the kinematics' of those angles.
void expect_every_view_at_its_pose(const fs::path& dir, const std::vector<JointVector>& poses) {
  const json j = read_views(dir);
  ASSERT_FALSE(j.is_discarded());
  ASSERT_TRUE(j["camera_info"].is_object());
  EXPECT_EQ(j["camera_info"]["width"], 640);
  EXPECT_EQ(j["camera_info"]["K"].size(), 9u);
  ASSERT_EQ(j["views"].size(), poses.size());
  const clearbag::control::ArmModel flange(clearbag::sawyer_description(0.0));
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const json& v = j["views"][i];
    const auto q = v["q_rad"].get<std::vector<double>>();
    ASSERT_EQ(q.size(), 7u);
    const JointVector qv = Eigen::Map<const JointVector>(q.data());
    EXPECT_LT((qv - poses[i]).cwiseAbs().maxCoeff(), 0.006) << "view " << i;
    const auto p = v["p_WE_m"].get<std::vector<double>>();
    EXPECT_LT(
        (Eigen::Vector3d(p[0], p[1], p[2]) - clearbag::control::tool_pose(flange, qv).translation())
            .norm(),
        1e-9);
    const cv::Mat img = cv::imread((dir / v["image"].get<std::string>()).string());
    EXPECT_EQ(img.cols, 640);
    EXPECT_EQ(img.rows, 360);
  }
}
}  // namespace

TEST(CalibrationViews, EveryPoseIsReachedAndItsViewRecordedThroughTheStandIn) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  const fs::path dir = clearbag::test::temp_dir("calib_views_all");
  const auto poses = near_poses();
  write_poses(dir / "poses.json", poses);
  Watch w(graph->nh());
  rt::Child& sim = start_stand_in(graph);
  rt::Child& control =
      graph->start_node("clearbag_control_node", control_args(dir / "poses.json", dir / "views"));
  ASSERT_TRUE(w.connected(30.0, /*estop_too=*/true)) << control.log_tail();
  ASSERT_TRUE(w.send_start(15.0)) << control.log_tail();
  ASSERT_TRUE(rt::wait_until([&] { return w.last().phase == "done"; }, 60.0))
      << w.last().phase << "\n"
      << control.log_tail();
  expect_every_view_at_its_pose(dir / "views", poses);
  // Through the guard: no command over 0.3 of a joint's speed limit.
  w.with([](Watch& x) {
    for (const auto& c : x.commands)
      for (int k = 0; k < 7; ++k)
        EXPECT_LE(std::abs(c.v[k]),
                  0.3 * clearbag::control::ArmModel(kSawyer).velocity_limit_rad_s[k] + 1e-9);
  });
  EXPECT_EQ(control.stop(), 0) << control.log_tail();
  EXPECT_EQ(sim.stop(), 0);
}

TEST(CalibrationViews, APoseOutsideTheWorkspaceIsRefusedBeforeAnythingMoves) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  const fs::path dir = clearbag::test::temp_dir("calib_views_refused");
  auto poses = near_poses();
  poses[1][0] += 2.2;  // turned behind the robot: the tool point leaves the box (x < 0.2 m)
  const clearbag::control::ArmModel arm(kSawyer);
  ASSERT_LT(clearbag::control::tool_pose(arm, poses[1]).translation().x(), 0.2);
  write_poses(dir / "poses.json", poses);
  Watch w(graph->nh());
  rt::Child& sim = start_stand_in(graph);
  ASSERT_TRUE(
      rt::wait_until([&] { return w.with([](Watch& x) { return !x.states.empty(); }); }, 30.0));
  rt::Child& control =
      graph->start_node("clearbag_control_node", control_args(dir / "poses.json", dir / "views"));
  const auto status = control.wait_exit(30.0);
  ASSERT_TRUE(status.has_value()) << control.log_tail();
  EXPECT_EQ(*status, 2);
  const std::string log = control.log_tail();
  EXPECT_NE(log.find("pose 2 of 3"), std::string::npos) << "log: " << log;
  EXPECT_NE(log.find("outside the workspace box"), std::string::npos) << log;
  EXPECT_TRUE(w.with([](Watch& x) { return x.commands.empty(); })) << "a command was published";
  w.with([](Watch& x) {
    for (const auto& s : x.states) EXPECT_EQ(s.q, kSawyer.q_neutral) << "the arm moved";
  });
  EXPECT_FALSE(fs::exists(dir / "views" / "views.json"));
  EXPECT_EQ(sim.stop(), 0);
}

TEST(CalibrationViews, AnEstopMidRunStopsTheArmAndNothingMovesUntilANewStart) {
  CLEARBAG_REQUIRE_ROS_GRAPH(graph);
  const fs::path dir = clearbag::test::temp_dir("calib_views_estop");
  const auto poses = near_poses();
  write_poses(dir / "poses.json", poses);
  Watch w(graph->nh());
  rt::Child& sim = start_stand_in(graph);
  rt::Child& control =
      graph->start_node("clearbag_control_node", control_args(dir / "poses.json", dir / "views"));
  ASSERT_TRUE(w.connected(30.0, /*estop_too=*/true)) << control.log_tail();
  ASSERT_TRUE(w.send_start(15.0)) << control.log_tail();
  // On the way to the second pose: the first view is recorded and the arm moves.
  ASSERT_TRUE(rt::wait_until(
      [&] {
        const json j = read_views(dir / "views");
        return !j.is_discarded() && j.contains("views") && j["views"].size() == 1u &&
               w.last().phase == "moving";
      },
      40.0))
      << w.last().phase << "\n"
      << control.log_tail();
  ASSERT_TRUE(rt::wait_until(
      [&] {
        return w.with(
            [](Watch& x) { return !x.commands.empty() && x.commands.back().v.norm() > 0.01; });
      },
      5.0))
      << "not moving toward the second pose";
  std_msgs::Bool press;
  press.data = true;
  const double t_estop = rt::now_s();
  w.estop.publish(press);
  ASSERT_TRUE(rt::wait_until(
      [&] {
        return w.with([](Watch& x) {
          return x.status.state == "waiting_for_start";
        }) && w.with([](Watch& x) { return x.status.stop_reason; }) == "stopped_robot_state: estop";
      },
      5.0))
      << control.log_tail();
  ASSERT_TRUE(
      rt::wait_until([&] { return w.with([](Watch& x) { return !x.robot_enabled; }); }, 5.0));
  // Zero within 0.1 s of the E-stop, and zero from then on.
  w.with([&](Watch& x) {
    double t_zero = -1;
    for (const auto& c : x.commands) {
      if (c.t_s <= t_estop) continue;
      if (t_zero < 0 && c.v.isZero(0.0)) t_zero = c.t_s;
      if (t_zero >= 0) EXPECT_TRUE(c.v.isZero(0.0)) << "a command moved after the E-stop";
    }
    ASSERT_GE(t_zero, 0.0);
    EXPECT_LT(t_zero - t_estop, 0.1);
  });
  // Released and enabled again: nothing moves without a start.
  press.data = false;
  w.estop.publish(press);
  std_msgs::Bool on;
  on.data = true;
  ASSERT_TRUE(rt::wait_until(
      [&] {
        w.enable.publish(on);
        return rt::wait_until([&] { return w.with([](Watch& x) { return x.robot_enabled; }); },
                              0.1);
      },
      10.0))
      << "the stand-in did not enable again";
  const std::size_t n_states = w.with([](Watch& x) { return x.states.size(); });
  const std::size_t n_cmds = w.with([](Watch& x) { return x.commands.size(); });
  ASSERT_TRUE(rt::wait_until(
      [&] { return w.with([&](Watch& x) { return x.states.size() > n_states + 100; }); }, 10.0))
      << "the stand-in stopped reporting";
  w.with([&](Watch& x) {
    for (std::size_t i = n_states; i < x.states.size(); ++i)
      EXPECT_LT((x.states[i].q - x.states[n_states].q).cwiseAbs().maxCoeff(), 1e-12)
          << "the arm moved without a start";
    for (std::size_t i = n_cmds; i < x.commands.size(); ++i)
      EXPECT_TRUE(x.commands[i].v.isZero(0.0));
  });
  // A new start runs the pose list again from its first pose, to the end.
  ASSERT_TRUE(w.send_start(15.0)) << control.log_tail();
  ASSERT_TRUE(rt::wait_until([&] { return w.last().phase == "done"; }, 60.0))
      << w.last().phase << "\n"
      << control.log_tail();
  expect_every_view_at_its_pose(dir / "views", poses);
  EXPECT_EQ(control.stop(), 0) << control.log_tail();
  EXPECT_EQ(sim.stop(), 0);
}
