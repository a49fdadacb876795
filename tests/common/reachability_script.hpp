#pragma once
// One scene for the reachability choice on every robot: two grasps that a planner proposes in a
// fixed pattern, the bigger cluster at a pose whose lift ends at the wrist limit (with
// ExecutorConfig::turn_before_carrying off: the grasp's half turn nearest the arm's start) and the
// smaller at a pose the arm carries through. The de-noiser decides on the first; the pipeline's
// dry run must replace it by the second on the kinematic robot, the MuJoCo robot in process and
// the ROS control node alike. The poses are those of KinematicDryRun.FlagsAGraspWhoseLift...
#include <string>

#include "clearbag/core/grasp.hpp"
#include "clearbag/io/grasp_planner.hpp"
#include "clearbag/pipeline/grasp_pipeline.hpp"

namespace clearbag::test {

inline GraspPose unreachable_grasp() {
  return {{0.5180784863139076, -0.00962266510183578, -0.015}, 0.5640992905535729};
}
inline GraspPose reachable_grasp() {
  return {{0.5962558741506168, 0.03919162273948748, -0.015}, 0.43700339345559486};
}
// Frame k proposes the reachable grasp when k % 3 == 2, else the unreachable one: after 29 frames
// the unreachable cluster holds 20 of 29 (the de-noiser's early decision), the reachable 9.
inline GraspPose scripted_grasp(long k) {
  return k % 3 == 2 ? reachable_grasp() : unreachable_grasp();
}

// The pipeline settings of the scene on every robot (the executor's turn before carrying off).
inline pipeline::PipelineConfig reachability_scene_config() {
  pipeline::PipelineConfig c;
  c.executor.turn_before_carrying = false;
  return c;
}

// A planner that proposes scripted_grasp(k) (already in W) on its k-th frame.
class ScriptedPlanner final : public GraspPlanner {
 public:
  PlanResult plan(const RgbdFrame& frame) override {
    GraspProposal p;
    p.pose = scripted_grasp(k_++);
    p.stamp_s = frame.stamp_s;
    p.score = 1.0;
    PlanResult r;
    r.proposals.push_back(p);
    return r;
  }
  std::string name() const override { return "scripted"; }

 private:
  long k_ = 0;
};

}  // namespace clearbag::test
