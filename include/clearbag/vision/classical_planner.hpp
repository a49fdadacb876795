#pragma once
/// The paper's classical grasp planner (section II-C-1) in three variants, behind GraspPlanner.
///
/// Steps (paper text and code): Gaussian blur, grey, Canny, external contours; the ball from a
/// median blur, an HSV in-range threshold, erode, dilate, the largest blob and its minimum
/// enclosing circle; per contour the centroid (image moments), the perimeter and the line angle;
/// among contours with perimeter > threshold, the one whose centroid lies closest outside
/// 1.1 x the ball radius from the ball centre. The proposals are that ranking, best first.
///
/// - `classical-exact` (ClassicalExactPlanner): the steps literally, at full resolution, new images
///   every frame. The reference.
/// - `classical` (ClassicalPlanner): the same choice, fast: buffers kept across frames, the same
///   (bit-identical) edge map and contours, and the ball searched in a copy reduced by an integer
///   factor (area averaging standing in for most of the 15x15 median blur, which is ~90 % of the
///   exact planner's time at 1280x720).
/// - `classical-depth` (DepthAwareClassicalPlanner): the paper's future work. Contours whose
///   surroundings are raised above the table in the depth image rank higher; robust to the mostly
///   missing depth of clear film (windows without enough readings count as unknown, not as 0 m).
///
/// A planner object keeps workspace buffers and is not thread-safe; use one per thread.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "clearbag/io/grasp_planner.hpp"
#include "clearbag/vision/classical_config.hpp"
#include "clearbag/vision/contour_geometry.hpp"

namespace clearbag::vision {

/// Everything a classical planner saw in its last frame (for overlays, tests and debugging).
struct ClassicalDetection {
  double px_scale = 1.0;              ///< image px per reference px used for this frame
  std::optional<Ball> ball;           ///< the accepted ball, if any
  std::optional<Ball> rejected_ball;  ///< the largest blob when it was too small to be the ball
  std::vector<std::vector<cv::Point>> contours;    ///< all external edge contours [px]
  std::vector<std::optional<ContourStats>> stats;  ///< per contour; nullopt = degenerate, skipped
  std::vector<RankedContour> ranking;              ///< qualifying contours, best first
  std::string no_grasp_reason;  ///< "no_ball", "ball_too_small" or "no_contour"; empty when found
};

/// Image px per reference px for this frame: config.px_scale when set; else, with a camera model,
/// its scale at the image centre [px/m] over config.reference_px_per_m; else the width over
/// config.reference_width_px.
double image_px_scale(const RgbdFrame& frame, const ClassicalConfig& config);

/// Nearest odd kernel size to k_ref * scale, at least 1.
int scaled_odd_kernel(int k_ref, double scale);

/// Base of the three planners: validation, ranking to proposals, mapping to W.
class ClassicalPlannerBase : public GraspPlanner {
 public:
  /// Throws ConfigError when the config is invalid.
  explicit ClassicalPlannerBase(const ClassicalConfig& config = ClassicalConfig{});

  /// Plans on one frame. Throws InputError for frames that fail validate_frame() (empty image,
  /// wrong type, NaN depth, ...). No grasp reasons: "no_ball" (no orange blob), "ball_too_small"
  /// (the largest blob's circle has radius <= ball_min_radius_px), "no_contour" (no
  /// non-degenerate contour longer than min_perimeter_px outside the ball's clearance).
  /// Proposals (at most max_proposals, best first): uv_px = contour centroid, theta_image_rad = its
  /// principal axis, score = exp(-cost) (cost = clearance in ball radii, less the depth bonus for
  /// `classical-depth`), pose when the frame has a camera model.
  PlanResult plan(const RgbdFrame& frame) final;

  /// What the last plan() saw.
  const ClassicalDetection& last_detection() const { return detection_; }
  const ClassicalConfig& config() const { return config_; }

 protected:
  /// Fills detection_ (ball, contours, stats, ranking or no_grasp_reason) for a validated frame.
  virtual void detect(const RgbdFrame& frame) = 0;

  ClassicalConfig config_;
  ClassicalDetection detection_;
};

/// The paper's steps literally (the reference implementation).
class ClassicalExactPlanner final : public ClassicalPlannerBase {
 public:
  using ClassicalPlannerBase::ClassicalPlannerBase;
  std::string name() const override { return "classical-exact"; }

 protected:
  void detect(const RgbdFrame& frame) override;
};

/// The fast default: same choice as the exact planner, buffers reused across frames.
class ClassicalPlanner : public ClassicalPlannerBase {
 public:
  using ClassicalPlannerBase::ClassicalPlannerBase;
  std::string name() const override { return "classical"; }

 protected:
  void detect(const RgbdFrame& frame) override;

 private:
  // workspace, reused across frames
  cv::Mat grey_, blurred_, edges_, small_, small_blur_, hsv_, mask_;
  std::vector<std::vector<cv::Point>> ball_contours_;
};

/// The fast planner re-ranked by height above the table from the depth image.
class DepthAwareClassicalPlanner final : public ClassicalPlanner {
 public:
  using ClassicalPlanner::ClassicalPlanner;
  std::string name() const override { return "classical-depth"; }

 protected:
  void detect(const RgbdFrame& frame) override;

 private:
  std::vector<float> samples_;
};

/// Table depth [m] of a depth image: the given quantile of the readings within [min_m, max_m];
/// nullopt when fewer than min_samples readings are valid. Looks at every stride_px-th pixel of
/// every stride_px-th row. `buffer` is reused.
std::optional<double> table_depth_m(const cv::Mat& depth_m, double min_m, double max_m,
                                    double quantile, int min_samples, std::vector<float>& buffer,
                                    int stride_px = 1);

/// Height [m] above table_m of the window of half-size half_px around uv: table_m minus the given
/// quantile of the valid readings in the window; nullopt when fewer than min_samples are valid.
std::optional<double> window_height_m(const cv::Mat& depth_m, const Eigen::Vector2d& uv_px,
                                      int half_px, double table_m, double min_m, double max_m,
                                      double quantile, int min_samples, std::vector<float>& buffer);

/// Names accepted by make_classical_planner, default first: classical, classical-exact,
/// classical-depth.
const std::vector<std::string>& classical_planner_names();

/// The planner of that name. Throws InputError listing the valid names for an unknown one, and
/// ConfigError for an invalid config.
std::unique_ptr<ClassicalPlannerBase> make_classical_planner(const std::string& name,
                                                             const ClassicalConfig& config = {});

}  // namespace clearbag::vision
