#pragma once
/// Camera models: how a pixel of the colour image maps to a point in the robot base frame W.
///
/// Pixels: (u, v) with u to the right and v down, in pixels of the image the model is for; pixel
/// centres at integer coordinates. Camera frame C as in OpenCV: x right, y down, z along the
/// optical axis. Depth is the distance along the optical axis z_C [m]. See docs/frames.md.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <optional>

namespace clearbag {

/// Maps image pixels to the workspace and back.
class CameraModel {
 public:
  virtual ~CameraModel() = default;

  /// Point in W seen at pixel uv [px]. With depth_m (metres along the optical axis, > 0) the point
  /// at that depth; without, the point where the pixel's ray meets the grasp plane z_W =
  /// grasp_z_m(). Returns nullopt when the ray misses that plane (it points away from it).
  virtual std::optional<Eigen::Vector3d> pixel_to_world(
      const Eigen::Vector2d& uv_px, std::optional<double> depth_m = {}) const = 0;

  /// Pixel [px] at which the point p_W [m] is seen; nullopt when it is behind the camera.
  virtual std::optional<Eigen::Vector2d> world_to_pixel(const Eigen::Vector3d& p_W) const = 0;

  /// Height of the plane that pixels without depth are mapped onto [m, in W].
  virtual double grasp_z_m() const = 0;

  /// Where the pixel's ray meets the horizontal plane z_W = z_W_m [m]; nullopt when it misses it
  /// (parallel, or behind the camera). Found from two points of the ray at depth 1 m and 2 m, so it
  /// holds for any model; a model that ignores depth (the flat one) gives its grasp-plane point.
  std::optional<Eigen::Vector3d> pixel_to_plane(const Eigen::Vector2d& uv_px, double z_W_m) const;

  /// Image size the model is for [px].
  virtual int width_px() const = 0;
  virtual int height_px() const = 0;

  /// Yaw about +z_W [rad, in [0, pi)] of a line through pixel uv at undirected image angle
  /// theta_image_rad (counter-clockwise on screen from the u axis). Computed by mapping a short
  /// segment along the line onto the grasp plane, so it holds for any model.
  double image_angle_to_yaw(const Eigen::Vector2d& uv_px, double theta_image_rad) const;

  /// The inverse: the image angle [rad, in [0, pi)] at which a line of yaw theta_W_rad through the
  /// point p_W appears.
  double yaw_to_image_angle(const Eigen::Vector3d& p_W, double theta_W_rad) const;
};

/// The paper's flat mapping: a pixel's offset from the image centre, divided by a fixed scale, is a
/// workspace offset from the point c under the image centre. Image u runs along +x_W, image v along
/// -y_W: p_W = c + ((u - u0) / s, -(v - v0) / s, 0). It ignores perspective and depth, and so is
/// only approximate for a tilted camera (see the sim's measurement of how much).
class ScaleShiftCameraModel final : public CameraModel {
 public:
  /// px_per_m: scale at the table [px/m] (> 0); centre_px: image centre (u0, v0) [px];
  /// p_W_centre: the point under the image centre, at grasp height [m]; size of the image [px].
  ScaleShiftCameraModel(double px_per_m, Eigen::Vector2d centre_px, Eigen::Vector3d p_W_centre,
                        int width_px, int height_px);

  /// The paper's numbers for a full 1280x720 frame: 22 px/cm, centre (640, 360),
  /// c = (0.545, 0.086, -0.015) m.
  static ScaleShiftCameraModel paper_full_frame();
  /// The same mapping for the paper's 64x36 data frames (the centre quarter resized by 1/10):
  /// 2.2 px/cm, centre (32, 18).
  static ScaleShiftCameraModel paper_data_frame();

  std::optional<Eigen::Vector3d> pixel_to_world(const Eigen::Vector2d& uv_px,
                                                std::optional<double> depth_m = {}) const override;
  std::optional<Eigen::Vector2d> world_to_pixel(const Eigen::Vector3d& p_W) const override;
  double grasp_z_m() const override { return p_W_centre_.z(); }
  int width_px() const override { return width_px_; }
  int height_px() const override { return height_px_; }

  /// The same mapping for an image of w x h pixels taken with the same lens: the scale is the
  /// height ratio (a RealSense colour mode of another aspect ratio crops the sensor's sides, so its
  /// vertical field of view stays) and the centre keeps its offset from the image centre, scaled.
  /// Approximate at another aspect ratio; the pinhole model from camera_info is exact. Throws
  /// ConfigError for a non-positive size.
  ScaleShiftCameraModel resized(int width_px, int height_px) const;

  double px_per_m() const { return px_per_m_; }
  const Eigen::Vector2d& centre_px() const { return centre_px_; }
  const Eigen::Vector3d& p_W_centre() const { return p_W_centre_; }

 private:
  double px_per_m_;
  Eigen::Vector2d centre_px_;
  Eigen::Vector3d p_W_centre_;
  int width_px_, height_px_;
};

/// Pinhole intrinsics with the plumb_bob lens distortion of ROS camera_info (OpenCV's 5-parameter
/// model: radial k1, k2, k3 and tangential p1, p2, in normalised image coordinates). All zero = a
/// rectified image (RealSense colour streams report zeros or small Brown-Conrady terms).
struct PinholeIntrinsics {
  double fx = 0, fy = 0;               ///< focal lengths [px]
  double cx = 0, cy = 0;               ///< principal point [px]
  int width = 0, height = 0;           ///< image size [px]
  std::array<double, 5> distortion{};  ///< k1, k2, p1, p2, k3 (camera_info D order) [-]

  /// Throws InputError naming the field when a focal length or size is not positive, or a value
  /// is not finite.
  void validate() const;
  bool has_distortion() const;
  /// Normalised ideal coordinates (x/z, y/z) to the pixel they appear at, distortion applied.
  Eigen::Vector2d project_normalised(const Eigen::Vector2d& xy) const;
  /// The inverse: the normalised ideal coordinates of a (distorted) pixel, by fixed-point
  /// iteration as OpenCV's undistortPoints (exact for no distortion).
  Eigen::Vector2d normalise_pixel(const Eigen::Vector2d& uv_px) const;
  /// Intrinsics of the sub-image starting at (u0, v0) of size w x h.
  PinholeIntrinsics cropped(int u0, int v0, int w, int h) const;
  /// Intrinsics after resizing the image to w x h (OpenCV's pixel-centre convention).
  PinholeIntrinsics resized(int w, int h) const;
};

/// A pinhole camera at pose X_WC (the camera frame C in W, any rotation: a camera turned about its
/// axis included), with the lens distortion of its intrinsics. Pixels without depth are
/// intersected with the grasp plane z_W = grasp_z.
class PinholeCameraModel final : public CameraModel {
 public:
  PinholeCameraModel(PinholeIntrinsics K, Eigen::Isometry3d X_WC, double grasp_z_m);

  std::optional<Eigen::Vector3d> pixel_to_world(const Eigen::Vector2d& uv_px,
                                                std::optional<double> depth_m = {}) const override;
  std::optional<Eigen::Vector2d> world_to_pixel(const Eigen::Vector3d& p_W) const override;
  double grasp_z_m() const override { return grasp_z_m_; }
  int width_px() const override { return K_.width; }
  int height_px() const override { return K_.height; }

  const PinholeIntrinsics& intrinsics() const { return K_; }
  const Eigen::Isometry3d& X_WC() const { return X_WC_; }

  /// Depth [m, along z_C] of the point p_W.
  double depth_of(const Eigen::Vector3d& p_W) const;

 private:
  PinholeIntrinsics K_;
  Eigen::Isometry3d X_WC_;
  double grasp_z_m_;
};

/// A camera looking at the point p_W_target from p_W_eye, with the image's u axis as close to
/// +x_W as the view allows (the real setup's image x runs along base +x). Returns X_WC. A
/// convenience for set-ups without a calibration; a calibrated pose is a full X_WC.
Eigen::Isometry3d look_at(const Eigen::Vector3d& p_W_eye, const Eigen::Vector3d& p_W_target,
                          const Eigen::Vector3d& u_axis_hint_W = Eigen::Vector3d::UnitX());

}  // namespace clearbag
