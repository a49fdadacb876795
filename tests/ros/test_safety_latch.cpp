// The robot-state latch: what latches, what a start needs, and that a start refused while the
// robot is not ready is not kept for later.
#include <gtest/gtest.h>

#include "clearbag/ros/safety_latch.hpp"

namespace cr = clearbag::ros;

namespace {
cr::RobotAssembly enabled() {
  cr::RobotAssembly a;
  a.enabled = true;
  return a;
}
}  // namespace

TEST(SafetyLatch, NoRobotStateMeansNoStartUnlessNotRequired) {
  cr::SafetyLatch strict;
  EXPECT_EQ(strict.current_cause(), cr::RobotStopCause::kNoRobotState);
  EXPECT_FALSE(strict.request_start());
  cr::SafetyLatch lax(/*require_robot_state=*/false);
  EXPECT_TRUE(lax.request_start());
}

TEST(SafetyLatch, EstopErrorDisableAndCollisionEachLatchUntilEnabledAndANewStart) {
  auto estop = enabled();
  estop.stopped = true;
  estop.enabled = false;
  estop.estop_button = 1;
  auto error = enabled();
  error.error = true;
  auto disabled = enabled();
  disabled.enabled = false;
  auto pressed_only = enabled();  // the button before `stopped` follows it
  pressed_only.estop_button = 1;
  const std::pair<cr::RobotAssembly, cr::RobotStopCause> cases[] = {
      {estop, cr::RobotStopCause::kEstop},
      {error, cr::RobotStopCause::kError},
      {disabled, cr::RobotStopCause::kDisabled},
      {pressed_only, cr::RobotStopCause::kEstop}};
  for (const auto& [report, cause] : cases) {
    cr::SafetyLatch l;
    l.on_robot_state(enabled());
    ASSERT_TRUE(l.request_start());
    EXPECT_TRUE(l.on_robot_state(report)) << cr::to_string(cause);
    EXPECT_TRUE(l.latched());
    EXPECT_EQ(l.latch_cause(), cause);
    EXPECT_FALSE(l.request_start()) << "started while " << cr::to_string(cause);
    l.on_robot_state(enabled());  // enabled again: still latched without a start
    EXPECT_TRUE(l.latched());
    EXPECT_EQ(l.current_cause(), cr::RobotStopCause::kNone);
    EXPECT_TRUE(l.request_start());
    EXPECT_FALSE(l.latched());
  }
  cr::SafetyLatch l;
  l.on_robot_state(enabled());
  EXPECT_TRUE(l.on_collision(true));
  EXPECT_EQ(l.latch_cause(), cr::RobotStopCause::kCollision);
  EXPECT_FALSE(l.request_start());
  l.on_collision(false);
  EXPECT_TRUE(l.request_start());
}

TEST(SafetyLatch, ASecondReportDoesNotRelatchOrChangeTheCause) {
  cr::SafetyLatch l;
  auto estop = enabled();
  estop.stopped = true;
  EXPECT_TRUE(l.on_robot_state(estop));
  auto disabled = enabled();
  disabled.enabled = false;
  EXPECT_FALSE(l.on_robot_state(disabled));
  EXPECT_EQ(l.latch_cause(), cr::RobotStopCause::kEstop);
}
