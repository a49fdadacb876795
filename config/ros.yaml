# Parameters of the clearbag ROS nodes: one file, loaded by launch/sawyer.launch and
# launch/sim.launch into each node's private namespace. Every value here is the default in
# include/clearbag/ros/ros_config.hpp (and of the structs of modules vision and control it
# embeds); names are the C++ field names, which are also the CLI's (`clearbag detect --planner
# / --config`, `clearbag track --tool-length`). Units: SI (m, rad, s, Hz, N).

# The robot cell, shared by every node (include/clearbag/control/robot_cell.hpp, docs/frames.md
# "The robot cell"): a preset, a cell JSON file, then single fields over it. A node's own cell/
# parameters override these.
clearbag_cell:
  preset: clearbag              # clearbag (fingertips on the z = -0.015 m plane; the simulation's) | paper (the authors' flange heights: fingertips tool_length_m lower)
  tool_length_m: 0.15           # right_hand flange to fingertip centre [m]
  # file: /path/to/cell.json    # a cell JSON file ({"preset": .., "tool_length_m": .., "table_z_m": ..}): replaces preset and tool_length_m
  # table_z_m: -0.028           # table top in W [m] (measured: docs/robot.md "Table height")
  # grasp_z_m, floor_z_m, lift_p_WE, workspace_min_W, workspace_max_W: see robot_cell.hpp

clearbag_vision_node:
  planner: classical            # classical | classical-exact | classical-depth | border | learned | image_centre (plumbing only)
  planner_config: ""            # JSON config of the classical or border planner, as `clearbag detect --config` ("" = defaults)
  planner_model: ""             # model file of the learned planner, as `clearbag detect --model` ("" = the default model)
  rate_hz: 10.0                 # planning and publishing rate [Hz], > 0
  base_frame: base              # frame_id of the proposals (robot base W)
  proposals_topic: /clearbag/proposals
  overlay_topic: /clearbag/overlay
  markers_topic: /clearbag/markers/proposals   # rviz MarkerArray of the proposals (while subscribed)
  publish_overlay: true         # debug image, drawn only while someone subscribes
  max_proposals: 5              # proposals kept per frame, >= 1
  lockstep: false               # simulation only: plan every frame in order, no pacing or stale drop, exact pairing, no frame before the first camera_info (docs/ros.md "Lock-step")
  camera:
    color_topic: /camera/color/image_raw        # bgr8 (rgb8 accepted)
    depth_topic: /camera/aligned_depth_to_color/image_raw   # 16UC1 mm, registered to colour (realsense align_depth:=true); the unaligned /camera/depth/image_rect_raw is refused with the pinhole model
    info_topic: /camera/color/camera_info       # optional; "" = do not subscribe
    use_depth: true             # false = colour only
    max_skew_s: 0.02            # colour/depth stamps further apart are not a pair [s]
    max_frame_age_s: 0.25       # a pair older than this (since it arrived) is dropped [s]
    queue_size: 5               # [messages], >= 1
    sync: approximate           # approximate (ApproximateTime within max_skew_s) | exact (equal stamps: RealSense align_depth, the sim node)
  camera_model:                 # docs/calibration.md
    model: paper                # paper (scale-shift below, scaled to the image size) | pinhole (camera_info K, D + the pose below) | none
    # paper: the scale-shift mapping as measured on reference_width_px x reference_height_px frames;
    # these values are the paper's preset (22 px/cm, image centre, c under it). Re-measure them
    # whenever the camera moves, or use pinhole with a calibrated pose.
    px_per_m: 2200.0            # scale at the table [px/m]
    centre_px: [640.0, 360.0]   # pixel over p_W_centre [px]
    # p_W_centre: [0.545, 0.086, -0.015]  # point under centre_px, at grasp height, in W [m]; unset: the paper's (0.545, 0.086) at grasp_z_m
    reference_width_px: 1280
    reference_height_px: 720
    # pinhole: where the camera is, X_WC (camera_color_optical_frame in base)
    pose_source: look_at        # look_at | X_WC | file (clearbag calibrate hand-eye --output) | tf (base -> the colour image's frame_id)
    camera_eye_W: [0.545, 0.086, 0.60]      # look_at: camera centre in W [m]
    camera_target_W: [0.545, 0.086, -0.015] # look_at: a point on the optical axis in W [m]
    p_WC: [0.545, 0.086, 0.60]  # X_WC: camera centre in W [m]
    rpy_WC: [3.141592653589793, 0.0, 0.0]   # X_WC: fixed-axis roll, pitch, yaw [rad] (URDF rpy); this one looks straight down, u along +x_W
    pose_file: ""               # file: the camera pose JSON
    # grasp_z_m: -0.015         # grasp plane height in W [m] (both models; paper: p_W_centre's z too); unset: the robot cell's grasp_z_m

clearbag_control_node:
  behaviour: grasp              # grasp (de-noiser + grasp executor) | home (move to q_neutral and hold) | calibration_views | hover (docs/calibration.md)
  proposals_topic: /clearbag/proposals
  start_topic: /clearbag/start  # std_msgs/Empty: start moving
  stop_topic: /clearbag/stop    # std_msgs/Empty: safe stop
  status_topic: /clearbag/control_status
  markers_topic: /clearbag/markers/control     # rviz MarkerArray: de-noiser clusters, decision, the cell (10 Hz while subscribed)
  proposals_ack_topic: /clearbag/lockstep/proposals_received   # with robot/lockstep: echo of each proposals stamp (std_msgs/Header)
  max_proposal_age_s: 0.5       # proposals older than this are ignored [s] (wall: since arrival; /use_sim_time: since the frame's stamp)
  home_gain_1_s: 1.0            # joint-space gain of the move to q_neutral [1/s]
  max_perceive_s: 10.05         # grasp pipeline: perception ends this long after the first frame (a forced decision) [s]
  max_execute_s: 90.0           # grasp pipeline: the execution's time limit [s]
  home_speed_ratio: 0.3         # homing's share of each joint's velocity limit, (0, 1] (Intera's move_to_neutral: 0.3)
  robot_state_topic: /robot/state   # intera_core_msgs/RobotAssemblyState: E-stop, error, disable latch a stop
  collision_topic: /robot/limb/right/collision_detection_state   # intera_core_msgs/CollisionDetectionState ("" = not watched)
  require_robot_state: true     # a start needs /robot/state enabled and clear
  exit_when_stopped: true       # leave once the safe stop has been held
  robot:
    joint_state_topic: /robot/joint_states
    command_topic: /robot/limb/right/joint_command
    gripper_command_topic: /clearbag/gripper/command
    gripper_state_topic: /clearbag/gripper/state
    gripper: clearbag           # clearbag (the two topics above; the sim node) or intera (Sawyer's gripper, below)
    intera_gripper:             # used with gripper: intera; topic names as in Intera's SDK, unverified on hardware
      command_topic: /io/end_effector/right_gripper/command   # intera_core_msgs/IOComponentCommand
      state_topic: /io/end_effector/right_gripper/state       # intera_core_msgs/IODeviceStatus
      min_position_m: 0.0       # smallest commanded opening [m]
      max_position_m: 0.041667  # largest commanded opening [m] (electric gripper)
      device: electric          # electric (position_m + holding_force_n, calibrate) | clicksmart (one bool grip_signal; topics /io/end_effector/<id>/*)
      grip_signal: grip         # clicksmart: the endpoint's grip signal
      grip_below_m: 0.02        # clicksmart: an opening below this closes (grip true) [m]
      calibrate_on_start: true  # electric: send calibrate when is_calibrated is false; a start waits for ready
      max_holding_force_n: 10.0 # holding_force_n = the executor's close_force_n clamped to [0, this] [N]
    rate_hz: 100.0              # JointCommand rate [Hz], 100..1000 (Sawyer stops the arm after a 0.2 s gap)
    realtime_priority: 10       # SCHED_FIFO priority of the command thread (and mlockall), 0..99 (0 = normal); warns if refused
    joint_command_timeout_s: 0.2  # published latched on command_timeout_topic at start (std_msgs/Float64), (0, 1] s
    command_timeout_topic: /robot/limb/right/joint_command_timeout
    dry_run: false              # true: joint commands, timeout and gripper commands go under dry_run_prefix; the arm does not move
    dry_run_prefix: /clearbag/dry_run
    lockstep: false             # simulation only, needs /use_sim_time and rate_hz 200: one cycle per sim-node joint state (docs/ros.md "Lock-step")
    lockstep_cycle_topic: /clearbag/lockstep/cycle   # clearbag_msgs/LockstepCycle after each cycle's JointCommand
    guard:
      joint_state_timeout_s: 0.1    # safe stop when joint states are older [s]
      command_timeout_s: 0.1        # zero velocity when the behaviour's command is older [s]
      velocity_scale: 0.3           # share of Sawyer's joint velocity limits allowed, (0, 1]; the executor's speeds scale with it. 0.3 bring-up, 1.0 the paper's speeds
      position_margin_rad: 0.02     # no motion toward a limit closer than this [rad]
      limit_violation_tol_rad: 0.01 # safe stop when a joint is beyond a limit by more [rad]
      stop_hold_s: 0.1              # zero velocity this long after a stop, then silence [s]
  denoiser:                     # control::DenoiserConfig
    window_s: 10.0
    max_count: 300
    neighbour_radius_m: 0.01
    theta_bin_rad: 0.0872664626
    early_decision: true
    early_share: 0.6
    early_min_count: 20
  executor:                     # control::ExecutorConfig
    pregrasp_height_m: 0.10
    move_duration_s: 8.0
    descend_duration_s: 2.0
    lift_duration_s: 5.5
    hold_s: 2.0
    close_force_n: 10.0
    max_linear_speed_m_s: 0.15
    max_angular_speed_rad_s: 0.45
    abort_if_nothing_held: true  # abort after the close when nothing is between the fingers
    open_opening_m: 0.042        # commanded opening when open [m] ("open")
    held_min_opening_m: 0.0005   # holding if the closed opening stays above this [m] ("held") ...
    held_min_force_fraction: 0.5 # ... or the force reaches this share of close_force_n
    turn_before_carrying: true   # true: the grasp's half turn that leaves the lift at most a quarter turn
  reachability:                 # pipeline::ReachabilityConfig (docs/pipeline.md)
    enabled: true               # dry-run the decision on the kinematic arm; another cluster when it fails
    min_cluster_size: 5         # least members of an alternative cluster
    object_width_m: 0.006       # what the dry run's fingers close on [m]
    min_move_duration_s: 8.0    # the dry run's pre-grasp move lasts at least this [s]
  calibration_views:            # behaviour calibration_views: the hand-eye views through a pose list (docs/calibration.md)
    pose_file: ""               # {"poses": [{"q_rad": [7 angles]}, ...]}; every pose and move checked against the joint limits, workspace box and floor before motion
    output_dir: calibration_views   # views.json + view_NN.png, for `clearbag calibrate hand-eye --folder`
    speed_ratio: 0.1            # each move's share of the joint velocity limits, (0, 1] (the guard's velocity_scale caps it too)
    gain_1_s: 1.0               # joint-space gain of each move [1/s]
    tolerance_rad: 0.005        # at the pose when every joint is this close [rad]
    settle_s: 1.0               # still this long before the view is taken [s]
    still_rad_s: 0.01           # still: every joint slower than this [rad/s] (and within tolerance_rad of where it stopped)
    move_timeout_s: 60.0        # a pose not reached and still in this long fails the run [s]
    frame_timeout_s: 3.0        # no colour frame (or camera_info) this long after the request fails the run [s]
    color_topic: /camera/color/image_raw
    info_topic: /camera/color/camera_info
    board_squares_x: 7          # the board written into views.json (clearbag calibrate board)
    board_squares_y: 5
    board_square_m: 0.025
    board_marker_m: 0.018
  hover:                        # behaviour hover: the fingertips height_m above a table point (docs/calibration.md, "The hover check")
    p_W_table: [0.545, 0.086, -0.028]   # the table point in W [m] (clearbag calibrate hover prints it for a pixel)
    height_m: 0.05              # [m]
    max_linear_speed_m_s: 0.05  # [m/s]
    max_angular_speed_rad_s: 0.2  # [rad/s]
    settle_s: 3.0               # after the trajectory, to converge [s]

clearbag_sim_node:
  world: kinematic              # kinematic (stand-in, wall time) or mujoco (module sim's world, publishes /clock: set /use_sim_time)
  bag: crumpled                 # mujoco: flat or crumpled
  tips: tape                    # mujoco: tape or rubber
  cache_dir: out/sim_cache      # mujoco: settled bag states, shared with `clearbag sim trial`
  config: ""                    # mujoco: a system configuration file (`clearbag config print`'s form) whose sim section builds the world, its look included ("" = the defaults)
  lifted_height_m: 0.06         # mujoco: film above this counts as lifted (as `clearbag sim trial`) [m]
  max_real_time_factor: 1.0     # mujoco: never faster than this x real time (0 = as fast as the physics)
  joint_state_rate_hz: 100.0    # [Hz], Sawyer's default (mujoco: of simulated time)
  camera_rate_hz: 30.0          # [Hz] (mujoco: of simulated time, on the sim trial's frame grid)
  render_period_s: 0.5          # mujoco: a new render every this much sim time, fresh sensor noise on every frame (the sim trial's full fidelity) [s]
  lockstep: false               # mujoco: lock-step with the vision and control nodes (docs/ros.md "Lock-step")
  lockstep_timeout_s: 10.0      # mujoco, lock-step: longest wait for a proposals echo or a command cycle [s wall]
  proposals_ack_topic: /clearbag/lockstep/proposals_received
  width_px: 1280
  height_px: 720
  command_timeout_s: 0.2        # stop when commands stop for this long [s], as Sawyer
  seed: 0
  color_topic: /camera/color/image_raw
  depth_topic: /camera/aligned_depth_to_color/image_raw
  info_topic: /camera/color/camera_info
  robot:
    joint_state_topic: /robot/joint_states
    command_topic: /robot/limb/right/joint_command
    gripper_command_topic: /clearbag/gripper/command
    gripper_state_topic: /clearbag/gripper/state
