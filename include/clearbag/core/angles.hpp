#pragma once
/// Angles of a parallel-jaw grasp about the vertical. Radians everywhere.
///
/// A parallel gripper is symmetric under a half turn, so a grasp angle theta and theta + pi are the
/// same grasp: clearbag keeps grasp angles in [0, pi) and measures their differences modulo pi.

#include <cmath>

namespace clearbag {

inline constexpr double kPi = 3.14159265358979323846;

/// Wraps any finite angle [rad] into [0, pi). NaN stays NaN.
inline double wrap_half_turn(double theta_rad) {
  double t = std::fmod(theta_rad, kPi);
  if (t < 0.0) t += kPi;
  if (t >= kPi) t -= kPi;  // fmod rounding can land exactly on pi
  return t;
}

/// Wraps any finite angle [rad] into (-pi, pi].
inline double wrap_full_turn(double theta_rad) {
  double t = std::fmod(theta_rad + kPi, 2.0 * kPi);
  if (t <= 0.0) t += 2.0 * kPi;
  return t - kPi;
}

/// Distance in [0, pi/2] between two undirected angles [rad]: 179 and 1 degrees are 2 degrees
/// apart.
inline double undirected_angle_distance(double a_rad, double b_rad) {
  const double d = wrap_half_turn(a_rad - b_rad);
  return d > 0.5 * kPi ? kPi - d : d;
}

inline constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }
inline constexpr double rad_to_deg(double rad) { return rad * 180.0 / kPi; }

}  // namespace clearbag
