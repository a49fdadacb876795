#!/bin/bash
# One crumpled-bag trial through ROS: roscore + clearbag_sim_node (world: mujoco, /clock) +
# vision (classical) + control (grasp) on use_sim_time. Prints the control transitions and the
# ground-truth outcome. Env: SEED (0), CAM (camera Hz of sim time, 10; 30 with LOCKSTEP=1),
# LOCKSTEP (1: lock-step, docs/ros.md "Lock-step": the same trial as `clearbag sim trial
# --fidelity full --cache $OUT/cache`), LIMIT (wall s, 400), BUILD (build folder), OUT (logs and
# the settled-bag cache).
set -u
B=${BUILD:-$(cd "$(dirname "$0")/.." && pwd)/build}
D=${OUT:-/tmp/clearbag_ros_mujoco}; mkdir -p $D
PORT=$((20000 + RANDOM % 20000))
export ROS_MASTER_URI=http://127.0.0.1:$PORT ROS_IP=127.0.0.1 ROS_HOME=$D/home
mkdir -p $ROS_HOME
roscore -p $PORT > $D/roscore.log 2>&1 & CORE=$!
sleep 6
rosparam set /use_sim_time true
SEED=${SEED:-0}
if [ "${LOCKSTEP:-0}" = 1 ]; then
  SIM_ARGS="_lockstep:=true _max_real_time_factor:=0 _camera_rate_hz:=${CAM:-30}"
  VIS_ARGS="_lockstep:=true"
  CTL_ARGS="_robot/lockstep:=true _robot/rate_hz:=200"
else
  SIM_ARGS="_camera_rate_hz:=${CAM:-10}"; VIS_ARGS=""; CTL_ARGS=""
fi
T0=$(date +%s)
stdbuf -oL $B/clearbag_sim_node _world:=mujoco _bag:=crumpled _seed:=$SEED _cache_dir:=$D/cache $SIM_ARGS > $D/sim.log 2>&1 & SIM=$!
# wait for the sim node to come up (settling or cache); it logs its camera pose to 17 digits
for i in $(seq 1 120); do grep -q "camera_eye_W" $D/sim.log && break; sleep 1; done
EYE=$(sed -n 's/.*camera_eye_W \(\[[^]]*\]\).*/\1/p' $D/sim.log | head -1 | tr -d ' ')
TARGET=$(sed -n 's/.*camera_target_W \(\[[^]]*\]\).*/\1/p' $D/sim.log | head -1 | tr -d ' ')
stdbuf -oL $B/clearbag_vision_node _planner:=classical _camera_model/model:=pinhole _camera_model/camera_eye_W:=$EYE \
  _camera_model/camera_target_W:=$TARGET $VIS_ARGS > $D/vision.log 2>&1 & VIS=$!
stdbuf -oL $B/clearbag_control_node _behaviour:=grasp _robot/realtime_priority:=0 $CTL_ARGS > $D/control.log 2>&1 & CTL=$!
sleep 3
for i in $(seq 1 60); do
  rostopic pub -1 /clearbag/start std_msgs/Empty > /dev/null 2>&1
  grep -q "clearbag_control_node: started" $D/control.log && break
done
for i in $(seq 1 ${LIMIT:-400}); do grep -q "trial outcome" $D/sim.log && break; kill -0 $CTL 2>/dev/null || break; sleep 1; done
echo "wall $(( $(date +%s) - T0 )) s"
# The control node first, while the sim node still publishes /clock (its stop runs on sim time).
kill -INT $CTL 2>/dev/null; sleep 2
for p in $VIS $SIM; do kill -INT $p 2>/dev/null; done
sleep 3
for p in $CTL $VIS $SIM; do kill -0 $p 2>/dev/null && kill -KILL $p 2>/dev/null; done
kill -INT $CORE; sleep 2; kill -KILL $CORE 2>/dev/null
grep -h "settled\|clearbag_control_node: t=\|de-noiser decided\|safe stop\|lock-step: no\|FATAL\|ERROR" $D/sim.log $D/control.log $D/vision.log | head -40
grep -h "trial outcome" $D/sim.log
tail -1 $D/sim.log
