#pragma once
/// Contacts of the robot with its surroundings, read from MuJoCo's contact list: for telling a
/// collision (the arm or the gripper driven into the table) from a grasp. Used by the trials to
/// set the `collision` failure mode.
///
/// Which geoms are which, from the world's model (mjcf_builder.cpp):
///  - arm: every geom whose contype has collision_bits::kArm (the links' collision primitives and
///    the gripper housing). Their conaffinity is kTable only, so in this world the arm can touch
///    the table and nothing else (never the ball or the film);
///  - pads: the geoms named pad_l, pad_r (faces) and sole_l, sole_r (finger ends);
///  - table: the geom named "table".
/// The finger ends normally rest on film (a lying double layer is thicker than the 3 mm they keep
/// above the table at grasp height), so a pad-table contact with a large normal force means the
/// gripper was driven into the table.

#include <mujoco/mujoco.h>

namespace clearbag::sim {

/// The robot's contacts with the table at one instant.
struct RobotContacts {
  int arm_table_contacts = 0;      ///< contacts between arm geoms and the table
  double arm_table_force_n = 0.0;  ///< sum of their normal forces [N]
  int pad_table_contacts = 0;      ///< contacts between pad faces or soles and the table
  double pad_table_force_n = 0.0;  ///< sum of their normal forces [N]
};

/// The geom ids robot_table_contacts needs, looked up by name once per model (mj_name2id is a
/// search over the model's names: too slow for every 200 Hz control cycle). -1 where absent.
struct RobotContactGeoms {
  int table = -1;                  ///< the geom named "table"
  int pads[4] = {-1, -1, -1, -1};  ///< pad_l, pad_r, sole_l, sole_r
};

/// The ids of m's table and pad geoms (all -1 for a null model).
RobotContactGeoms robot_contact_geoms(const mjModel* m);

/// The robot-table contacts in d's current contact list (after a step or mj_forward), with the
/// geom ids from robot_contact_geoms(m). All zeros when the model has no table geom. Pure.
RobotContacts robot_table_contacts(const mjModel* m, const mjData* d,
                                   const RobotContactGeoms& geoms);

/// The same, looking the geoms up by name on every call. Returns all zeros for a model without a
/// geom named "table". Pure: reads m and d only.
RobotContacts robot_table_contacts(const mjModel* m, const mjData* d);

/// When contacts count as a collision.
struct CollisionLimits {
  /// Any arm-table contact with at least this normal force [N] (0: any contact at all).
  double arm_table_force_n = 0.0;
  /// Pads or soles pressing on the table with more than this normal force in total [N]: well
  /// above what the finger ends bear when they rest on film or touch the table in a grasp.
  double pad_table_force_n = 15.0;
};

/// True when c is a collision by the limits.
bool is_collision(const RobotContacts& c, const CollisionLimits& limits = {});

}  // namespace clearbag::sim
