// The border planner: grasps across the bag's sealed border (see border_planner.hpp).
#include "clearbag/vision/border_planner.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "clearbag/core/errors.hpp"
#include "clearbag/core/json_config.hpp"
#include "clearbag/vision/classical_planner.hpp"

namespace clearbag::vision {

namespace {
void require(bool ok, const char* field, const std::string& expected) {
  if (!ok) throw ConfigError(std::string("BorderConfig.") + field + ": expected " + expected);
}
bool positive(double x) { return std::isfinite(x) && x > 0.0; }

cv::Mat ellipse_kernel(double diameter_px) {
  const int k = std::max(1, static_cast<int>(std::lround(diameter_px)) | 1);
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k});
}
}  // namespace

double flange_clarity(const cv::Mat& hsv, const cv::Mat& film, const cv::Mat& ball,
                      const cv::Point2d& p, const cv::Point2d& tangent, const cv::Point2d& inward,
                      int half_samples, double step_px, double px_per_m, double mat_value,
                      const BorderConfig& c) {
  // Mean value (HSV V) of the film pixels in the rim band [0, rim_band_m] and in the body band
  // [body_band_min_m, body_band_max_m] inside the outline, along the chord; ball pixels skipped.
  double v_rim = 0, v_body = 0;
  int n_rim = 0, n_body = 0;
  const double dstep_px = 0.5;  // half-pixel steps inward: every pixel of a band is reached
  const double end_px = c.body_band_max_m * px_per_m;
  for (int k = -half_samples; k <= half_samples; ++k) {
    const cv::Point2d q0 = p + tangent * (k * step_px);
    for (double s = 0.5 * dstep_px; s <= end_px; s += dstep_px) {
      const double s_m = s / px_per_m;
      const bool rim = s_m <= c.rim_band_m;
      if (!rim && s_m < c.body_band_min_m) continue;
      const cv::Point2d q = q0 + inward * s;
      const int u = static_cast<int>(std::lround(q.x)), v = static_cast<int>(std::lround(q.y));
      if (u < 0 || v < 0 || u >= hsv.cols || v >= hsv.rows) continue;
      if (!film.at<std::uint8_t>(v, u) || ball.at<std::uint8_t>(v, u)) continue;
      const double val = hsv.at<cv::Vec3b>(v, u)[2];
      if (rim)
        v_rim += val, ++n_rim;
      else
        v_body += val, ++n_body;
    }
  }
  const int need = std::max(2, half_samples);
  if (n_rim < need || n_body < need) return std::nan("");
  v_rim /= n_rim;
  v_body /= n_body;
  const double haze = v_body - mat_value;  // how much brighter than the mat the body film is
  if (!(haze > c.clarity_min_contrast)) return std::nan("");
  return (v_body - v_rim) / haze;
}

double clarity_term(double clarity, const BorderConfig& c) {
  if (c.clarity_full <= 0 || !std::isfinite(clarity)) return 1.0;
  return std::clamp(c.clarity_floor + (1.0 - c.clarity_floor) * clarity / c.clarity_full,
                    c.clarity_floor, 1.0);
}

void BorderConfig::validate() const {
  require(work_width_px >= 32 && work_width_px <= 8192, "work_width_px", "[32, 8192] px");
  require(mat_hue_min >= 0 && mat_hue_max <= 179 && mat_hue_min < mat_hue_max, "mat_hue_min",
          "0 <= mat_hue_min < mat_hue_max <= 179");
  require(mat_hue_tolerance >= 1 && mat_hue_tolerance <= 90, "mat_hue_tolerance", "[1, 90]");
  require(mat_min_saturation >= 0 && mat_min_saturation <= 255, "mat_min_saturation", "[0, 255]");
  require(mat_min_value >= 0 && mat_min_value <= 255, "mat_min_value", "[0, 255]");
  require(film_min_value >= 0 && film_min_value <= 255, "film_min_value", "[0, 255]");
  require(std::isfinite(close_m) && close_m >= 0, "close_m", ">= 0 m");
  require(std::isfinite(open_m) && open_m >= 0, "open_m", ">= 0 m");
  require(positive(min_bag_area_m2), "min_bag_area_m2", "> 0 m^2");
  require(positive(sample_step_m), "sample_step_m", "> 0 m");
  require(positive(chord_m), "chord_m", "> 0 m");
  require(std::isfinite(inset_m) && inset_m >= 0, "inset_m", ">= 0 m");
  require(positive(ball_distance_m), "ball_distance_m", "> 0 m");
  require(std::isfinite(ball_clearance_m) && ball_clearance_m >= 0, "ball_clearance_m", ">= 0 m");
  require(std::isfinite(min_separation_m) && min_separation_m >= 0, "min_separation_m", ">= 0 m");
  require(max_proposals >= 1, "max_proposals", ">= 1");
  require(std::isfinite(corner_clearance_m) && corner_clearance_m >= 0, "corner_clearance_m",
          ">= 0 m");
  require(bent_straightness > 0 && bent_straightness <= 1, "bent_straightness", "(0, 1]");
  require(std::isfinite(depth_window_m) && depth_window_m >= 0, "depth_window_m", ">= 0 m");
  require(depth_min_samples >= 1, "depth_min_samples", ">= 1");
  require(std::isfinite(depth_band_m) && depth_band_m >= 0, "depth_band_m", ">= 0 m");
  require(std::isfinite(lying_seal_height_m), "lying_seal_height_m", "finite (< 0 = off) [m]");
  require(mat_depth_min_samples >= 1, "mat_depth_min_samples", ">= 1");
  require(positive(rim_band_m), "rim_band_m", "> 0 m");
  require(std::isfinite(body_band_min_m) && body_band_min_m >= rim_band_m, "body_band_min_m",
          ">= rim_band_m");
  require(std::isfinite(body_band_max_m) && body_band_max_m > body_band_min_m, "body_band_max_m",
          "> body_band_min_m");
  require(std::isfinite(clarity_full) && clarity_full >= 0, "clarity_full", ">= 0 (0 = off)");
  require(clarity_floor > 0 && clarity_floor <= 1, "clarity_floor", "(0, 1]");
  require(std::isfinite(clarity_min_contrast) && clarity_min_contrast >= 0, "clarity_min_contrast",
          ">= 0");
  require(std::isfinite(raised_seal_m) && raised_seal_m >= 0, "raised_seal_m", ">= 0 m");
  classical.validate();
}

std::optional<double> BorderPlanner::mat_height(const RgbdFrame& frame) const {
  // Every second pixel each way: thousands of readings even at the sensor's ~10 % returns.
  const CameraModel& cam = *frame.camera_model;
  const auto& cc = config_.classical;
  std::vector<double> z;
  for (int v = 0; v < frame.depth_m.rows; v += 2) {
    const float* row = frame.depth_m.ptr<float>(v);
    const std::uint8_t* mrow = mat_.ptr<std::uint8_t>(std::min(mat_.rows - 1, v / work_factor_));
    for (int u = 0; u < frame.depth_m.cols; u += 2) {
      if (!(row[u] >= cc.depth_min_valid_m && row[u] <= cc.depth_max_valid_m)) continue;
      if (!mrow[std::min(mat_.cols - 1, u / work_factor_)]) continue;
      if (const auto q = cam.pixel_to_world(Eigen::Vector2d(u, v), row[u]);
          q && std::isfinite(q->z()))
        z.push_back(q->z());
    }
  }
  if (static_cast<int>(z.size()) < config_.mat_depth_min_samples) return std::nullopt;
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  return z[z.size() / 2];
}

void BorderPlanner::map_on_surface(const RgbdFrame& frame, std::vector<GraspProposal>& proposals) {
  const CameraModel& cam = *frame.camera_model;
  const double px_per_m = detection_.px_per_m;
  const int half = std::max(1, static_cast<int>(std::lround(config_.depth_window_m * px_per_m)));
  const auto& cc = config_.classical;
  if (config_.lying_seal_height_m >= 0) detection_.mat_z_m = mat_height(frame);
  std::optional<double> lying_z;  // the plane of a seal lying on the mat
  if (detection_.mat_z_m) lying_z = *detection_.mat_z_m + config_.lying_seal_height_m;
  const double band_px = config_.depth_band_m * px_per_m / work_factor_;
  std::vector<float> vals;
  for (GraspProposal& p : proposals) {
    if (!p.pose) continue;
    const int u0 = static_cast<int>(std::lround(p.uv_px.x())),
              v0 = static_cast<int>(std::lround(p.uv_px.y()));
    vals.clear();
    for (int v = std::max(0, v0 - half); v <= std::min(frame.depth_m.rows - 1, v0 + half); ++v) {
      const float* row = frame.depth_m.ptr<float>(v);
      const std::uint8_t* frow =
          film_.ptr<std::uint8_t>(std::min(film_.rows - 1, v / work_factor_));
      const float* drow = inward_px_.ptr<float>(std::min(film_.rows - 1, v / work_factor_));
      for (int u = std::max(0, u0 - half); u <= std::min(frame.depth_m.cols - 1, u0 + half); ++u) {
        if (!(row[u] >= cc.depth_min_valid_m && row[u] <= cc.depth_max_valid_m)) continue;
        // The outline pixel shows the seal: with depth_band_m, only readings on the film within
        // that of the outline (the mat beside a raised seal lies farther along the ray, the film
        // farther in may be raised where the seal is not).
        if (config_.depth_band_m > 0) {
          const int uw = std::min(film_.cols - 1, u / work_factor_);
          if (!frow[uw] || drow[uw] > band_px) continue;
        }
        vals.push_back(row[u]);
      }
    }
    std::optional<Eigen::Vector3d> q;
    if (static_cast<int>(vals.size()) >= config_.depth_min_samples) {
      std::nth_element(vals.begin(), vals.begin() + vals.size() / 2, vals.end());
      q = cam.pixel_to_world(p.uv_px, vals[vals.size() / 2]);
    }
    // No film reading to go by, or one that puts the seal below the mat: the seal lies on it.
    if (lying_z && (!q || !q->allFinite() || q->z() < *lying_z))
      q = cam.pixel_to_plane(p.uv_px, *lying_z);
    if (!q || !q->allFinite()) continue;
    p.pose->p_WG.x() = q->x();
    p.pose->p_WG.y() = q->y();
  }
}

// clang-format off
#define CLEARBAG_BORDER_FIELDS(X) \
  X(raised_seal_m) X(work_width_px) X(mat_hue_min) X(mat_hue_max) X(mat_hue_tolerance) \
  X(mat_min_saturation) X(mat_min_value) X(film_min_value) X(close_m) X(open_m) \
  X(min_bag_area_m2) X(sample_step_m) X(chord_m) X(inset_m) X(corner_clearance_m) \
  X(bent_straightness) X(ball_distance_m) X(ball_clearance_m) X(min_separation_m) \
  X(max_proposals) X(depth_window_m) X(depth_min_samples) X(depth_band_m) \
  X(lying_seal_height_m) X(mat_depth_min_samples) X(rim_band_m) X(body_band_min_m) \
  X(body_band_max_m) X(clarity_full) X(clarity_floor) X(clarity_min_contrast)
// clang-format on

BorderConfig border_config_from_json(const nlohmann::json& j, const std::string& path) {
  BorderConfig c;
  detail::read_config_keys(
      j, path, [&c, &path](const std::string& key, const nlohmann::json& value) {
        if (key == "classical") {
          c.classical = classical_config_from_json(value, detail::field_path(path, key));
          return true;
        }
        CLEARBAG_BORDER_FIELDS(CLEARBAG_CONFIG_READ_FIELD)
        return false;
      });
  c.validate();
  return c;
}

nlohmann::json to_json(const BorderConfig& c) {
  nlohmann::json j = nlohmann::json::object();
  CLEARBAG_BORDER_FIELDS(CLEARBAG_CONFIG_WRITE_FIELD)
  j["classical"] = to_json(c.classical);
  return j;
}

BorderConfig load_border_config(const std::string& path) {
  return detail::load_json_config(
      path, "the border planner's config file",
      [](const nlohmann::json& j) { return border_config_from_json(j); });
}

BorderPlanner::BorderPlanner(const BorderConfig& config) : config_(config) { config_.validate(); }

PlanResult BorderPlanner::plan(const RgbdFrame& frame) {
  validate_frame(frame, name() + " planner input");
  const BorderConfig& c = config_;
  BorderDetection& d = detection_;
  d = BorderDetection{};
  // Scale: px of this frame per metre on the table; work on a copy reduced by an integer factor.
  d.px_per_m = image_px_scale(frame, c.classical) * c.classical.reference_px_per_m;
  const int f = std::max(1, (frame.width() + c.work_width_px - 1) / c.work_width_px);
  if (f > 1)
    cv::resize(frame.color_bgr, small_, {frame.width() / f, frame.height() / f}, 0, 0,
               cv::INTER_AREA);
  else
    frame.color_bgr.copyTo(small_);
  work_factor_ = f;
  const double s_px_per_m = d.px_per_m / f;  // in the work image
  const auto to_full = [f](const cv::Point2d& q) {
    return cv::Point2d((q.x + 0.5) * f - 0.5, (q.y + 0.5) * f - 0.5);
  };
  cv::cvtColor(small_, hsv_, cv::COLOR_BGR2HSV);

  // 1. The mat's hue: the histogram peak of saturated pixels in the green-cyan range.
  std::vector<int> hist(180, 0);
  for (int v = 0; v < hsv_.rows; ++v) {
    const cv::Vec3b* row = hsv_.ptr<cv::Vec3b>(v);
    for (int u = 0; u < hsv_.cols; ++u)
      if (row[u][1] >= c.mat_min_saturation && row[u][2] >= c.mat_min_value) ++hist[row[u][0]];
  }
  int best_h = -1, best_n = 0;
  for (int h = c.mat_hue_min; h <= c.mat_hue_max; ++h) {
    int n = 0;  // a 5-bin window: robust to a hue split between bins
    for (int k = -2; k <= 2; ++k) n += hist[std::clamp(h + k, 0, 179)];
    if (n > best_n) best_n = n, best_h = h;
  }
  const int total = hsv_.rows * hsv_.cols;
  if (best_h < 0 || best_n < total / 20) {
    d.no_grasp_reason = "no_mat";
    return PlanResult::none(d.no_grasp_reason);
  }
  d.mat_hue = best_h;
  const int lo = std::max(0, best_h - c.mat_hue_tolerance),
            hi = std::min(179, best_h + c.mat_hue_tolerance);
  cv::inRange(hsv_, cv::Scalar(lo, c.mat_min_saturation, c.mat_min_value), cv::Scalar(hi, 255, 255),
              mat_);

  // 2. The ball (the classical planner's HSV range), its largest blob and enclosing circle.
  const auto& bl = c.classical.ball_hsv_low;
  const auto& bh = c.classical.ball_hsv_high;
  cv::inRange(hsv_, cv::Scalar(bl[0], bl[1], bl[2]), cv::Scalar(bh[0], bh[1], bh[2]), ball_);
  std::optional<cv::Point2f> ball_c;
  float ball_r = 0.f;
  {
    std::vector<std::vector<cv::Point>> cs;
    cv::findContours(ball_.clone(), cs, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    double best_area = 0.0;
    int best = -1;
    for (std::size_t i = 0; i < cs.size(); ++i) {
      const double a = cv::contourArea(cs[i]);
      if (a > best_area) best_area = a, best = static_cast<int>(i);
    }
    // A ball: at least a disc of 1 cm radius (the real ball is 2 cm in radius).
    const double min_area = M_PI * std::pow(0.01 * s_px_per_m, 2);
    if (best >= 0 && best_area >= std::max(2.0, min_area)) {
      cv::Point2f centre;
      cv::minEnclosingCircle(cs[best], centre, ball_r);
      ball_c = centre;
      const cv::Point2d cf = to_full(centre);
      d.ball_uvr_px = Eigen::Vector3d(cf.x, cf.y, ball_r * f);
    }
  }

  // 3. The bag: neither mat nor dark; the ball filled in; closed, opened.
  cv::Mat bright;
  cv::inRange(hsv_, cv::Scalar(0, 0, c.film_min_value), cv::Scalar(179, 255, 255), bright);
  film_ = bright & ~mat_;
  film_ |= ball_;
  if (ball_c) cv::circle(film_, *ball_c, static_cast<int>(std::ceil(ball_r)), 255, cv::FILLED);
  if (c.close_m > 0)
    cv::morphologyEx(film_, film_, cv::MORPH_CLOSE, ellipse_kernel(c.close_m * s_px_per_m));
  if (c.open_m * s_px_per_m >= 2)
    cv::morphologyEx(film_, film_, cv::MORPH_OPEN, ellipse_kernel(c.open_m * s_px_per_m));
  std::vector<std::vector<cv::Point>> regions;
  cv::findContours(film_.clone(), regions, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const double min_area_px = c.min_bag_area_m2 * s_px_per_m * s_px_per_m;
  const auto touches_border = [&](const std::vector<cv::Point>& r) {
    const cv::Rect b = cv::boundingRect(r);
    return b.x <= 0 || b.y <= 0 || b.x + b.width >= film_.cols || b.y + b.height >= film_.rows;
  };
  int chosen = -1;
  double chosen_area = 0.0;
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const double a = cv::contourArea(regions[i]);
    if (a < min_area_px) continue;
    if (ball_c &&
        cv::pointPolygonTest(regions[i], *ball_c, false) >= 0) {  // the region with the ball
      chosen = static_cast<int>(i);
      break;
    }
    if (!ball_c && !touches_border(regions[i]) && a > chosen_area)
      chosen = static_cast<int>(i), chosen_area = a;
  }
  if (chosen < 0) {
    d.no_grasp_reason = "no_bag";
    return PlanResult::none(d.no_grasp_reason);
  }
  const std::vector<cv::Point>& outline = regions[chosen];

  // 4. Resample the outline by arc length.
  const double step_px = std::max(1.0, c.sample_step_m * s_px_per_m);
  std::vector<cv::Point2d> pts;
  {
    double carry = 0.0;
    const std::size_t n = outline.size();
    for (std::size_t i = 0; i < n; ++i) {
      const cv::Point2d a = outline[i], b = outline[(i + 1) % n];
      const double len = cv::norm(b - a);
      double t = carry;
      while (t < len) {
        pts.push_back(a + (b - a) * (t / len));
        t += step_px;
      }
      carry = t - len;
    }
  }
  const int m = static_cast<int>(pts.size());
  const int half = std::max(1, static_cast<int>(std::lround(c.chord_m * s_px_per_m / step_px)));
  if (m < 2 * half + 3) {
    d.no_grasp_reason = "no_bag";
    return PlanResult::none(d.no_grasp_reason);
  }
  d.outline_px.reserve(m);
  for (const auto& p : pts) d.outline_px.push_back(to_full(p));
  d.straightness.assign(m, 0.0);
  d.flange_clarity.assign(m, std::nan(""));
  // The mat's brightness (median value of the mat pixels): the reference for the film's haze.
  double mat_value = 0.0;
  {
    std::vector<int> vh(256, 0);
    int nm = 0;
    for (int v = 0; v < hsv_.rows; ++v) {
      const cv::Vec3b* row = hsv_.ptr<cv::Vec3b>(v);
      const std::uint8_t* mrow = mat_.ptr<std::uint8_t>(v);
      for (int u = 0; u < hsv_.cols; ++u)
        if (mrow[u]) ++vh[row[u][2]], ++nm;
    }
    for (int k = 0, acc = 0; k < 256; ++k)
      if ((acc += vh[k]) * 2 >= nm) {
        mat_value = k;
        break;
      }
  }

  // 5./6. Candidates along the outline.
  struct Cand {
    cv::Point2d uv;  // work image
    double theta, score;
    int sample;
  };
  std::vector<Cand> cands;
  const double margin_px = 2.0;
  const double inset_px = c.inset_m * s_px_per_m;
  const double clear_px = c.ball_clearance_m * s_px_per_m;
  const double far_px = c.ball_distance_m * s_px_per_m;
  double max_ball_dist = 1.0;
  if (ball_c)
    for (const auto& p : pts)
      max_ball_dist = std::max(max_ball_dist, cv::norm(p - cv::Point2d(*ball_c)));
  for (int i = 0; i < m; ++i) {
    const cv::Point2d a = pts[(i - half + m) % m], b = pts[(i + half) % m], p = pts[i];
    double arc = 0.0;
    for (int k = -half; k < half; ++k)
      arc += cv::norm(pts[(i + k + 1 + m) % m] - pts[(i + k + m) % m]);
    const cv::Point2d t = b - a;
    const double chord = cv::norm(t);
    if (arc <= 0 || chord <= 0) continue;
    const double straight = std::clamp(chord / arc, 0.0, 1.0);
    d.straightness[i] = straight;
    // The chord must lie inside the image: outlines cut by the image border are no seal.
    bool inside_image = true;
    for (int k = -half; k <= half && inside_image; ++k) {
      const cv::Point2d q = pts[(i + k + m) % m];
      inside_image = q.x > margin_px && q.y > margin_px && q.x < film_.cols - 1 - margin_px &&
                     q.y < film_.rows - 1 - margin_px;
    }
    if (!inside_image) continue;
    cv::Point2d n(-t.y / chord, t.x / chord);  // a normal; pointing inward?
    if (cv::pointPolygonTest(outline, p + n * std::max(1.0, inset_px), false) < 0) n = -n;
    const cv::Point2d g = p + n * inset_px;
    const double clarity = flange_clarity(hsv_, film_, ball_, p, t / chord, n, half, step_px,
                                          s_px_per_m, mat_value, c);
    d.flange_clarity[i] = clarity;
    if (cv::pointPolygonTest(outline, g, false) < 0 && inset_px >= 1.0) continue;  // a sliver
    double ball_term = 1.0, far_term = 1.0;
    if (ball_c) {
      const double dist = cv::norm(g - cv::Point2d(*ball_c));
      if (dist < clear_px) continue;
      ball_term = std::min(1.0, dist / far_px);
      far_term = 0.9 + 0.1 * dist / max_ball_dist;
    }
    cands.push_back({g, std::atan2(-t.y, t.x),
                     std::pow(straight, 4) * ball_term * far_term * clarity_term(clarity, c), i});
  }
  // A raised seal (lifted or folded film at the outline, seen in the depth) scores less:
  // height = median depth of the mat readings near the outline point - that of the film readings.
  if (c.raised_seal_m > 0 && frame.has_depth()) {
    const int half_px = std::max(1, static_cast<int>(std::lround(c.depth_window_m * d.px_per_m)));
    const auto& cc = c.classical;
    std::vector<float> mat_d, film_d;
    for (Cand& k : cands) {
      const cv::Point2d q = to_full(pts[k.sample]);
      const int u0 = static_cast<int>(std::lround(q.x)), v0 = static_cast<int>(std::lround(q.y));
      mat_d.clear();
      film_d.clear();
      for (int v = std::max(0, v0 - half_px); v <= std::min(frame.depth_m.rows - 1, v0 + half_px);
           ++v) {
        const float* row = frame.depth_m.ptr<float>(v);
        const int vw = std::min(film_.rows - 1, v / f);
        for (int u = std::max(0, u0 - half_px); u <= std::min(frame.depth_m.cols - 1, u0 + half_px);
             ++u) {
          if (!(row[u] >= cc.depth_min_valid_m && row[u] <= cc.depth_max_valid_m)) continue;
          (film_.at<std::uint8_t>(vw, std::min(film_.cols - 1, u / f)) ? film_d : mat_d)
              .push_back(row[u]);
        }
      }
      if (static_cast<int>(mat_d.size()) < c.depth_min_samples ||
          static_cast<int>(film_d.size()) < c.depth_min_samples)
        continue;  // unknown: no change
      std::nth_element(mat_d.begin(), mat_d.begin() + mat_d.size() / 2, mat_d.end());
      std::nth_element(film_d.begin(), film_d.begin() + film_d.size() / 2, film_d.end());
      const double height_m = mat_d[mat_d.size() / 2] - film_d[film_d.size() / 2];
      k.score /= 1.0 + std::max(0.0, height_m) / c.raised_seal_m;
    }
  }
  // Away from corners: the arc distance to the nearest bent sample (straightness < bent), up to
  // corner_clearance_m for the full score.
  {
    std::vector<double> to_bend(m, 1e9);
    const double corner_px = c.corner_clearance_m * s_px_per_m;
    for (int pass = 0; pass < 2; ++pass)
      for (int k = 0; k < 2 * m; ++k) {
        const int i = pass == 0 ? k % m : (2 * m - 1 - k) % m;
        const int prev = pass == 0 ? (i - 1 + m) % m : (i + 1) % m;
        to_bend[i] = d.straightness[i] < c.bent_straightness
                         ? 0.0
                         : std::min(to_bend[i], to_bend[prev] + step_px);
      }
    for (Cand& k : cands) k.score *= std::min(1.0, to_bend[k.sample] / std::max(1e-9, corner_px));
  }
  std::sort(cands.begin(), cands.end(),
            [](const Cand& x, const Cand& y) { return x.score > y.score; });
  PlanResult result;
  const double sep_px = c.min_separation_m * s_px_per_m;
  std::vector<cv::Point2d> kept;
  for (const Cand& k : cands) {
    if (static_cast<int>(result.proposals.size()) >= c.max_proposals) break;
    if (!(k.score > 0)) break;
    bool far_enough = true;
    for (const auto& q : kept) far_enough = far_enough && cv::norm(q - k.uv) >= sep_px;
    if (!far_enough) continue;
    kept.push_back(k.uv);
    GraspProposal gp;
    const cv::Point2d uv = to_full(k.uv);
    gp.uv_px = Eigen::Vector2d(uv.x, uv.y);
    double th = std::fmod(k.theta, M_PI);
    if (th < 0) th += M_PI;
    if (th >= M_PI) th -= M_PI;
    gp.theta_image_rad = th;
    gp.score = std::min(1.0, k.score);
    gp.stamp_s = frame.stamp_s;
    result.proposals.push_back(gp);
  }
  if (result.proposals.empty()) {
    d.no_grasp_reason = "no_border";
    return PlanResult::none(d.no_grasp_reason);
  }
  map_proposals_to_world(frame, result.proposals);
  if (frame.camera_model && frame.has_depth()) {
    if (c.depth_band_m > 0) cv::distanceTransform(film_, inward_px_, cv::DIST_L2, 3);
    map_on_surface(frame, result.proposals);
  }
  return result;
}

}  // namespace clearbag::vision
