// The robot's contacts with the table, from MuJoCo's contact list (see contacts.hpp).
#include "clearbag/sim/contacts.hpp"

#include "clearbag/sim/mjcf_builder.hpp"

namespace clearbag::sim {

namespace {
bool is_pad(int g, const int pads[4]) {
  for (int k = 0; k < 4; ++k)
    if (pads[k] >= 0 && g == pads[k]) return true;
  return false;
}
}  // namespace

RobotContactGeoms robot_contact_geoms(const mjModel* m) {
  RobotContactGeoms g;
  if (!m) return g;
  g.table = mj_name2id(m, mjOBJ_GEOM, "table");
  const char* names[4] = {"pad_l", "pad_r", "sole_l", "sole_r"};
  for (int k = 0; k < 4; ++k) g.pads[k] = mj_name2id(m, mjOBJ_GEOM, names[k]);
  return g;
}

RobotContacts robot_table_contacts(const mjModel* m, const mjData* d) {
  return robot_table_contacts(m, d, robot_contact_geoms(m));
}

RobotContacts robot_table_contacts(const mjModel* m, const mjData* d,
                                   const RobotContactGeoms& geoms) {
  RobotContacts c;
  if (!m || !d) return c;
  const int table = geoms.table;
  if (table < 0) return c;
  const int* pads = geoms.pads;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& con = d->contact[i];
    int other = -1;
    if (con.geom1 == table)
      other = con.geom2;
    else if (con.geom2 == table)
      other = con.geom1;
    if (other < 0) continue;
    const bool arm = (m->geom_contype[other] & collision_bits::kArm) != 0;
    const bool pad = is_pad(other, pads);
    if (!arm && !pad) continue;
    mjtNum f[6];
    mj_contactForce(m, d, i, f);  // f[0]: normal force in the contact frame [N]
    const double normal_n = f[0] > 0 ? f[0] : 0.0;
    if (arm) {
      ++c.arm_table_contacts;
      c.arm_table_force_n += normal_n;
    } else {
      ++c.pad_table_contacts;
      c.pad_table_force_n += normal_n;
    }
  }
  return c;
}

bool is_collision(const RobotContacts& c, const CollisionLimits& limits) {
  const bool arm = c.arm_table_contacts > 0 && c.arm_table_force_n >= limits.arm_table_force_n;
  return arm || c.pad_table_force_n > limits.pad_table_force_n;
}

}  // namespace clearbag::sim
