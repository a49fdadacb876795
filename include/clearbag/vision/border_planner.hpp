#pragma once
/// The border planner (`border`): grasps across the bag's sealed border, which holds with hard
/// (tape) fingertips where flat film slips.
///
/// Why: a pinch on flat film needs the fingertips to drag up a fold between them; hard, slippery
/// tape pads slide over the film instead (the paper's tape + flat result, 0/5). The seal of a
/// zip bag is a thick bead that the pad faces squeeze directly, and it lies on the bag's outline,
/// which a colour image shows well even where the film itself is nearly invisible.
///
/// Steps, on a copy reduced to at most `work_width_px` (every length in metres on the table,
/// converted with the frame's scale, see image_px_scale()):
///  1. the mat: the dominant saturated hue in the green-cyan range, and every pixel near it in hue
///     with enough saturation (shadowed mat keeps its hue and counts as mat);
///  2. the ball: the classical planner's HSV range, the largest blob and its enclosing circle;
///  3. the bag: pixels that are neither mat nor too dark (the arm), closed and opened by a few
///     millimetres, with the ball filled in; the connected region that holds the ball (or, without
///     a ball, the largest one clear of the image border);
///  4. its outer contour, resampled every `sample_step_m`; at each sample the tangent and the
///     straightness of a chord of +-`chord_m` (1 on a straight side, lower at corners);
///  5. candidates: the contour point moved `inset_m` inward (the fingers straddle the seal), the
///     line along the tangent; dropped where the chord touches the image border or the point is
///     within the ball's clearance;
///  6. score = straightness^4 x min(1, distance to the ball / `ball_distance_m`) (the seal near the
///     ball is pulled up and aside by the tent) x min(1, distance along the outline to a corner /
///     `corner_clearance_m`) x clarity_term(flange_clarity()) (a true seal has a clear flat
///     flange inside it; a fold of the bag or a raised layer is hazy to its edge), times a small
///     preference for the far side; the best are kept at least `min_separation_m` apart;
///  7. in W: with a camera model, through the median depth of the film readings within
///     `depth_band_m` of the outline near the point where there are readings (a tilted camera's
///     ray meets the grasp plane ~6 mm from the seal below it; the mat beside a raised seal lies
///     farther along the ray), else (and never below it) on the plane of a seal lying on the mat,
///     whose height the mat's own depth readings give; without depth, on the grasp plane
///     (map_proposals_to_world).
///
/// Works on any frame (real or simulated, 1280x720 or the paper's 64x36); no ground truth is used.
/// No-grasp reasons: "no_mat" (no green-cyan mat hue), "no_bag" (no region of film). A planner
/// object keeps buffers and is not thread-safe; use one per thread.

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clearbag/io/grasp_planner.hpp"
#include "clearbag/vision/classical_config.hpp"

namespace clearbag::vision {

/// Settings of the border planner. validate() throws ConfigError naming the field.
struct BorderConfig {
  int work_width_px = 640;  ///< the frame is reduced by an integer factor to at most this width
  int mat_hue_min = 35;     ///< the mat's hue is searched in [min, max] (OpenCV H, 0..179)
  int mat_hue_max = 100;
  int mat_hue_tolerance = 12;   ///< mat pixels lie within this of the mat's hue [H units]
  int mat_min_saturation = 70;  ///< ... and have at least this saturation (film is pale) [0..255]
  int mat_min_value = 20;       ///< ... and this value (shadowed mat counts) [0..255]
  int film_min_value = 70;      ///< darker non-mat pixels (the arm, the gripper) are not film
  double close_m = 0.006;       ///< closing of the film mask (bridges thin gaps) [m]
  double open_m = 0.003;        ///< opening of the film mask (drops speckle) [m]
  double min_bag_area_m2 = 0.003;  ///< a bag region covers at least this much table [m^2]
  double sample_step_m = 0.005;    ///< contour samples every this much arc length [m]
  double chord_m = 0.025;          ///< half-length of the tangent chord [m]
  /// Grasp point this far inside the outline [m]. The outline is the seal's centre line (the film
  /// ends at the seal); the pad faces catch the seal bead only within a few millimetres of the
  /// closing plane, so the aim is on it, a little inside.
  double inset_m = 0.002;
  double corner_clearance_m = 0.04;  ///< full score this far (along the outline) from a corner [m]
  double bent_straightness = 0.97;   ///< samples less straight than this count as corners
  double ball_distance_m = 0.06;     ///< border points nearer the ball than this score less [m]
  double ball_clearance_m =
      0.035;  ///< border points nearer the ball centre than this are dropped [m]
  double min_separation_m = 0.03;  ///< between kept proposals [m]
  int max_proposals = 5;           ///< length of the ranked list (>= 1)
  /// With depth and a camera model, each proposal is mapped through the median depth of the valid
  /// readings within +-depth_window_m of it (the surface under a tilted camera's ray, not the
  /// grasp plane 1 cm above it) when there are at least depth_min_samples; else on the plane.
  double depth_window_m = 0.015;
  int depth_min_samples = 5;
  /// > 0: only the readings on the film within this of the outline (in the table plane) count
  /// toward that median: the outline pixel shows the seal, and where the seal is raised the mat
  /// beside it lies farther along the ray (the grasp would go beyond the seal). 0 = all readings
  /// in the window [m].
  double depth_band_m = 0.004;
  /// With depth and a camera model: where a proposal has fewer than depth_min_samples film
  /// readings, or where they put it below this plane, it lies where its ray meets the plane
  /// lying_seal_height_m above the mat (the centre of a seal bead lying on the table). The mat's
  /// height is the median height of its own depth readings over the frame (at least
  /// mat_depth_min_samples of them; else, or with lying_seal_height_m < 0, the camera model's
  /// grasp plane). Why: the grasp plane is 13 mm above the table, and a tilted camera's ray
  /// through a lying seal meets it ~7-11 mm nearer the camera, inside the bag on its far side,
  /// where the sparse depth returns often leave no film reading near the outline [m].
  double lying_seal_height_m = 0.0015;
  int mat_depth_min_samples = 200;
  /// With depth: a candidate whose film near the outline stands h above the mat around it (the
  /// medians of the film and the mat readings within +-depth_window_m) scores 1 / (1 + h /
  /// raised_seal_m): a lifted or folded seal is harder to catch. 0 = off (the default: not shown
  /// to help, docs/trials.md) [m].
  double raised_seal_m = 0.0;
  /// The flange test (flange_clarity(), clarity_term()). A true seal has a flat flange of clear
  /// film along it (one layer each side, no crinkle: the mat shows through), so the film just
  /// inside the outline is darker than the hazy film deeper in; where the outline is a fold of
  /// the bag or a raised layer (the seal folded over or under it), the film is hazy to its edge.
  double rim_band_m = 0.005;       ///< the rim band: [0, this] inside the outline [m]
  double body_band_min_m = 0.012;  ///< the body band: [min, max] inside the outline [m]
  double body_band_max_m = 0.024;
  /// Clarity at which a candidate keeps its full score; below, the score falls linearly to
  /// clarity_floor at clarity 0 (and stays there for negative clarity). 0 = off [-].
  double clarity_full = 0.4;
  double clarity_floor = 0.1;  ///< (0, 1]
  /// Below this brightness of the body film over the mat, the clarity is not measured (term 1)
  /// [HSV V units, 0..255].
  double clarity_min_contrast = 15.0;
  ClassicalConfig classical;  ///< ball HSV range and the pixel scale (reference px per m)
  void validate() const;
};

/// Reads a BorderConfig from JSON: every key optional (missing keys keep their default; the key
/// "classical" holds a ClassicalConfig object); unknown keys and bad values are ConfigError naming
/// the key (core/json_config.hpp). Calls validate().
/// `path` names the object in messages ("planners.border"; "" for a file of its own).
BorderConfig border_config_from_json(const nlohmann::json& j, const std::string& path = "");
/// Every field (the classical part as an object).
nlohmann::json to_json(const BorderConfig& config);
/// Reads a JSON file (see border_config_from_json); throws InputError naming the path.
BorderConfig load_border_config(const std::string& path);

/// The flange's clarity at an outline point p (work image px): with V the HSV value, the mean V
/// of the film in the body band less that in the rim band (along the chord of +-half_samples
/// samples, step_px apart, along `tangent`; bands measured along `inward`, both unit vectors),
/// over the body band's brightness above the mat (mat_value): ~0 where the film is equally hazy
/// to the outline (a fold, a raised layer), up to 0.65 where the rim is clear (the renderer's
/// flange). Film pixels only (`film` mask), ball pixels skipped. NaN when either band has fewer
/// than max(2, half_samples) pixels or the body is less than clarity_min_contrast above the mat.
double flange_clarity(const cv::Mat& hsv, const cv::Mat& film, const cv::Mat& ball,
                      const cv::Point2d& p, const cv::Point2d& tangent, const cv::Point2d& inward,
                      int half_samples, double step_px, double px_per_m, double mat_value,
                      const BorderConfig& config);
/// The score factor for a clarity: 1 when NaN or clarity >= clarity_full (or clarity_full = 0),
/// clarity_floor at clarity <= 0, linear between.
double clarity_term(double clarity, const BorderConfig& config);

/// What the last plan() saw, in pixels of the frame given (for overlays and tests).
struct BorderDetection {
  double px_per_m = 0.0;                       ///< scale used [px/m]
  std::optional<int> mat_hue;                  ///< the mat's hue [OpenCV H]
  std::optional<Eigen::Vector3d> ball_uvr_px;  ///< ball centre u, v and radius [px]
  std::vector<cv::Point2d> outline_px;         ///< the bag's outer contour, resampled [px]
  std::vector<double> straightness;            ///< per outline sample, in [0, 1]
  /// Per outline sample: the flange's clarity (flange_clarity(); NaN where not measured).
  std::vector<double> flange_clarity;
  /// The mat's height from its depth readings [m, z in W] (with depth, a camera model and
  /// lying_seal_height_m >= 0; see BorderConfig::lying_seal_height_m).
  std::optional<double> mat_z_m;
  std::string no_grasp_reason;
};

/// The border planner behind GraspPlanner.
class BorderPlanner final : public GraspPlanner {
 public:
  /// Throws ConfigError for an invalid config.
  explicit BorderPlanner(const BorderConfig& config = {});
  /// Throws InputError for frames that fail validate_frame(). Proposals (at most max_proposals,
  /// best first) carry uv_px, theta_image_rad (along the border), score in (0, 1] and, with a
  /// camera model, the pose in W.
  PlanResult plan(const RgbdFrame& frame) override;
  std::string name() const override { return "border"; }
  const BorderDetection& last_detection() const { return detection_; }
  const BorderConfig& config() const { return config_; }

 private:
  void map_on_surface(const RgbdFrame& frame, std::vector<GraspProposal>& proposals);
  std::optional<double> mat_height(const RgbdFrame& frame) const;  ///< see BorderDetection::mat_z_m
  BorderConfig config_;
  BorderDetection detection_;
  cv::Mat small_, hsv_, mat_, film_, ball_, labels_, inward_px_;
  int work_factor_ = 1;  ///< the work image is the frame reduced by this factor
};

}  // namespace clearbag::vision
