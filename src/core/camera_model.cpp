#include "clearbag/core/camera_model.hpp"

#include <cmath>
#include <sstream>

#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"

namespace clearbag {

namespace {
// Length of the segment used to carry angles between image and plane: long enough to be well
// above rounding, short enough that perspective does not bend it.
constexpr double kAngleProbePx = 4.0;
constexpr double kAngleProbeM = 0.005;
}  // namespace

std::optional<Eigen::Vector3d> CameraModel::pixel_to_plane(const Eigen::Vector2d& uv_px,
                                                           double z_W_m) const {
  if (!std::isfinite(z_W_m)) return std::nullopt;
  const auto p1 = pixel_to_world(uv_px, 1.0), p2 = pixel_to_world(uv_px, 2.0);
  if (!p1 || !p2) return std::nullopt;
  if ((*p2 - *p1).norm() < 1e-12) return pixel_to_world(uv_px);  // depth is ignored: a flat model
  // A point of the ray is affine in its depth d: z(d) = z1 + (d - 1) (z2 - z1).
  const double dz = p2->z() - p1->z();
  if (std::abs(dz) < 1e-12) return std::nullopt;  // the ray runs parallel to the plane
  const double depth_m = 1.0 + (z_W_m - p1->z()) / dz;
  if (!(depth_m > 0.0)) return std::nullopt;  // the plane lies behind the camera
  return pixel_to_world(uv_px, depth_m);
}

double CameraModel::image_angle_to_yaw(const Eigen::Vector2d& uv_px, double theta_image_rad) const {
  const Eigen::Vector2d d_px(std::cos(theta_image_rad), -std::sin(theta_image_rad));
  const auto p0 = pixel_to_world(uv_px - 0.5 * kAngleProbePx * d_px);
  const auto p1 = pixel_to_world(uv_px + 0.5 * kAngleProbePx * d_px);
  if (!p0 || !p1) return std::nan("");
  const Eigen::Vector3d d_W = *p1 - *p0;
  return wrap_half_turn(std::atan2(d_W.y(), d_W.x()));
}

double CameraModel::yaw_to_image_angle(const Eigen::Vector3d& p_W, double theta_W_rad) const {
  const Eigen::Vector3d d_W(std::cos(theta_W_rad), std::sin(theta_W_rad), 0.0);
  const auto uv0 = world_to_pixel(p_W - 0.5 * kAngleProbeM * d_W);
  const auto uv1 = world_to_pixel(p_W + 0.5 * kAngleProbeM * d_W);
  if (!uv0 || !uv1) return std::nan("");
  const Eigen::Vector2d d_px = *uv1 - *uv0;
  return wrap_half_turn(std::atan2(-d_px.y(), d_px.x()));
}

ScaleShiftCameraModel::ScaleShiftCameraModel(double px_per_m, Eigen::Vector2d centre_px,
                                             Eigen::Vector3d p_W_centre, int width_px,
                                             int height_px)
    : px_per_m_(px_per_m),
      centre_px_(std::move(centre_px)),
      p_W_centre_(std::move(p_W_centre)),
      width_px_(width_px),
      height_px_(height_px) {
  if (!(px_per_m > 0.0) || !std::isfinite(px_per_m)) {
    std::ostringstream os;
    os << "ScaleShiftCameraModel: px_per_m must be a positive number, got " << px_per_m;
    throw ConfigError(os.str());
  }
  if (width_px <= 0 || height_px <= 0) {
    std::ostringstream os;
    os << "ScaleShiftCameraModel: image size must be positive, got " << width_px << "x"
       << height_px;
    throw ConfigError(os.str());
  }
}

ScaleShiftCameraModel ScaleShiftCameraModel::paper_full_frame() {
  return {2200.0, {640.0, 360.0}, {0.545, 0.086, -0.015}, 1280, 720};
}

ScaleShiftCameraModel ScaleShiftCameraModel::paper_data_frame() {
  return {220.0, {32.0, 18.0}, {0.545, 0.086, -0.015}, 64, 36};
}

ScaleShiftCameraModel ScaleShiftCameraModel::resized(int w, int h) const {
  if (w <= 0 || h <= 0) {
    std::ostringstream os;
    os << "ScaleShiftCameraModel::resized: image size must be positive, got " << w << "x" << h;
    throw ConfigError(os.str());
  }
  if (w == width_px_ && h == height_px_) return *this;
  const double s = static_cast<double>(h) / height_px_;
  const Eigen::Vector2d half_ref(0.5 * width_px_, 0.5 * height_px_);
  const Eigen::Vector2d centre = Eigen::Vector2d(0.5 * w, 0.5 * h) + s * (centre_px_ - half_ref);
  return {px_per_m_ * s, centre, p_W_centre_, w, h};
}

std::optional<Eigen::Vector3d> ScaleShiftCameraModel::pixel_to_world(
    const Eigen::Vector2d& uv_px,
    std::optional<double> /*depth_m: the flat model ignores it*/) const {
  const Eigen::Vector2d d = (uv_px - centre_px_) / px_per_m_;
  return p_W_centre_ + Eigen::Vector3d(d.x(), -d.y(), 0.0);
}

std::optional<Eigen::Vector2d> ScaleShiftCameraModel::world_to_pixel(
    const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d d = p_W - p_W_centre_;
  return Eigen::Vector2d(centre_px_.x() + d.x() * px_per_m_, centre_px_.y() - d.y() * px_per_m_);
}

void PinholeIntrinsics::validate() const {
  auto bad = [](const char* field, double value, const char* expected) {
    std::ostringstream os;
    os << "PinholeIntrinsics: " << field << " must be " << expected << ", got " << value;
    throw InputError(os.str());
  };
  if (!(fx > 0) || !std::isfinite(fx)) bad("fx", fx, "a positive number of pixels");
  if (!(fy > 0) || !std::isfinite(fy)) bad("fy", fy, "a positive number of pixels");
  if (!std::isfinite(cx)) bad("cx", cx, "finite");
  if (!std::isfinite(cy)) bad("cy", cy, "finite");
  if (width <= 0) bad("width", width, "positive");
  if (height <= 0) bad("height", height, "positive");
  for (double d : distortion)
    if (!std::isfinite(d)) bad("distortion", d, "finite");
}

bool PinholeIntrinsics::has_distortion() const {
  for (double d : distortion)
    if (d != 0.0) return true;
  return false;
}

Eigen::Vector2d PinholeIntrinsics::project_normalised(const Eigen::Vector2d& xy) const {
  const auto& [k1, k2, p1, p2, k3] = distortion;
  const double x = xy.x(), y = xy.y(), r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  const double yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  return {fx * xd + cx, fy * yd + cy};
}

Eigen::Vector2d PinholeIntrinsics::normalise_pixel(const Eigen::Vector2d& uv_px) const {
  const Eigen::Vector2d xy_d((uv_px.x() - cx) / fx, (uv_px.y() - cy) / fy);
  if (!has_distortion()) return xy_d;
  // x = (x_d - tangential(x)) / radial(x), iterated from x = x_d. A RealSense lens converges in a
  // few steps; the loop ends when a step moves less than 1e-12 (about 1e-9 px).
  const auto& [k1, k2, p1, p2, k3] = distortion;
  Eigen::Vector2d xy = xy_d;
  for (int i = 0; i < 50; ++i) {
    const double x = xy.x(), y = xy.y(), r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dx = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    const double dy = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
    const Eigen::Vector2d next((xy_d.x() - dx) / radial, (xy_d.y() - dy) / radial);
    const double step = (next - xy).norm();
    xy = next;
    if (step < 1e-12) break;
  }
  return xy;
}

PinholeIntrinsics PinholeIntrinsics::cropped(int u0, int v0, int w, int h) const {
  PinholeIntrinsics K = *this;
  K.cx -= u0;
  K.cy -= v0;
  K.width = w;
  K.height = h;
  return K;
}

PinholeIntrinsics PinholeIntrinsics::resized(int w, int h) const {
  // OpenCV maps pixel centres: u' + 0.5 = (u + 0.5) * w / width.
  const double sx = static_cast<double>(w) / width;
  const double sy = static_cast<double>(h) / height;
  PinholeIntrinsics K = *this;
  K.fx *= sx;
  K.fy *= sy;
  K.cx = (cx + 0.5) * sx - 0.5;
  K.cy = (cy + 0.5) * sy - 0.5;
  K.width = w;
  K.height = h;
  return K;
}

PinholeCameraModel::PinholeCameraModel(PinholeIntrinsics K, Eigen::Isometry3d X_WC,
                                       double grasp_z_m)
    : K_(K), X_WC_(X_WC), grasp_z_m_(grasp_z_m) {
  K_.validate();
  if (!X_WC_.matrix().allFinite())
    throw InputError("PinholeCameraModel: X_WC has non-finite entries");
  if (!std::isfinite(grasp_z_m)) throw InputError("PinholeCameraModel: grasp_z_m is not finite");
}

std::optional<Eigen::Vector3d> PinholeCameraModel::pixel_to_world(
    const Eigen::Vector2d& uv_px, std::optional<double> depth_m) const {
  // Ray through the pixel in C, scaled so that its z_C component is 1 (the lens distortion
  // removed first).
  const Eigen::Vector2d xy = K_.normalise_pixel(uv_px);
  const Eigen::Vector3d ray_C(xy.x(), xy.y(), 1.0);
  if (depth_m) {
    if (!(*depth_m > 0.0) || !std::isfinite(*depth_m)) return std::nullopt;
    return X_WC_ * (ray_C * *depth_m);
  }
  const Eigen::Vector3d ray_W = X_WC_.linear() * ray_C;
  const Eigen::Vector3d& p_WCo = X_WC_.translation();
  if (std::abs(ray_W.z()) < 1e-12) return std::nullopt;
  const double s = (grasp_z_m_ - p_WCo.z()) / ray_W.z();
  if (!(s > 0.0)) return std::nullopt;
  return p_WCo + s * ray_W;
}

std::optional<Eigen::Vector2d> PinholeCameraModel::world_to_pixel(
    const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d p_C = X_WC_.inverse() * p_W;
  if (!(p_C.z() > 1e-9)) return std::nullopt;
  return K_.project_normalised(Eigen::Vector2d(p_C.x() / p_C.z(), p_C.y() / p_C.z()));
}

double PinholeCameraModel::depth_of(const Eigen::Vector3d& p_W) const {
  return (X_WC_.inverse() * p_W).z();
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& p_W_eye, const Eigen::Vector3d& p_W_target,
                          const Eigen::Vector3d& u_axis_hint_W) {
  const Eigen::Vector3d z_C = (p_W_target - p_W_eye).normalized();
  Eigen::Vector3d x_C = u_axis_hint_W - u_axis_hint_W.dot(z_C) * z_C;
  if (x_C.norm() < 1e-9)
    throw InputError("look_at: the u-axis hint is parallel to the view direction");
  x_C.normalize();
  const Eigen::Vector3d y_C = z_C.cross(x_C);  // image v axis; right-handed x_C, y_C, z_C
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() << x_C, y_C, z_C;
  X_WC.translation() = p_W_eye;
  return X_WC;
}

}  // namespace clearbag
