#include "clearbag/vision/classical_planner.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/errors.hpp"

namespace clearbag::vision {

double image_px_scale(const RgbdFrame& frame, const ClassicalConfig& config) {
  if (config.px_scale > 0.0) return config.px_scale;
  if (frame.camera_model) {
    // Size of one pixel on the grasp plane at the image centre, along u and along v.
    const Eigen::Vector2d c(0.5 * (frame.width() - 1), 0.5 * (frame.height() - 1));
    const auto p0 = frame.camera_model->pixel_to_world(c);
    const auto pu = frame.camera_model->pixel_to_world(c + Eigen::Vector2d(1.0, 0.0));
    const auto pv = frame.camera_model->pixel_to_world(c + Eigen::Vector2d(0.0, 1.0));
    if (p0 && pu && pv) {
      const double m_per_px = 0.5 * ((*pu - *p0).norm() + (*pv - *p0).norm());
      if (m_per_px > 0.0 && std::isfinite(m_per_px))
        return 1.0 / m_per_px / config.reference_px_per_m;
    }
  }
  return static_cast<double>(frame.width()) / config.reference_width_px;
}

int scaled_odd_kernel(int k_ref, double scale) {
  const double k = k_ref * scale;
  const long n = 2 * std::lround((k - 1.0) / 2.0) + 1;
  return static_cast<int>(std::max(1L, n));
}

namespace {

int scaled_iterations(int it_ref, double scale) {
  return static_cast<int>(std::max(0L, std::lround(it_ref * scale)));
}

// Median blur, HSV in-range, erode, dilate, largest blob's circle: the paper code's ball finder,
// on `color` whose pixels are `scale` reference px each. Buffers are the caller's.
std::optional<Ball> find_ball(const cv::Mat& color, double scale, const ClassicalConfig& c,
                              cv::Mat& blurred, cv::Mat& hsv, cv::Mat& mask,
                              std::vector<std::vector<cv::Point>>& contours) {
  cv::medianBlur(color, blurred, scaled_odd_kernel(c.ball_median_kernel_px, scale));
  cv::cvtColor(blurred, hsv, cv::COLOR_BGR2HSV);
  cv::inRange(hsv, cv::Scalar(c.ball_hsv_low[0], c.ball_hsv_low[1], c.ball_hsv_low[2]),
              cv::Scalar(c.ball_hsv_high[0], c.ball_hsv_high[1], c.ball_hsv_high[2]), mask);
  const int n_erode = scaled_iterations(c.ball_erode_iterations, scale);
  const int n_dilate = scaled_iterations(c.ball_dilate_iterations, scale);
  if (n_erode > 0) cv::erode(mask, mask, cv::Mat(), cv::Point(-1, -1), n_erode);
  if (n_dilate > 0) cv::dilate(mask, mask, cv::Mat(), cv::Point(-1, -1), n_dilate);
  return largest_blob_circle(mask, contours);
}

// Accepts or rejects the ball, computes per-contour stats and the ranking; sets the reason.
void finish_detection(ClassicalDetection& d, std::optional<Ball> ball, const ClassicalConfig& c) {
  d.stats.clear();
  d.stats.reserve(d.contours.size());
  for (const auto& contour : d.contours) d.stats.push_back(contour_stats(contour));
  if (!ball) {
    d.no_grasp_reason = "no_ball";
    return;
  }
  if (!(ball->radius_px > c.ball_min_radius_px * d.px_scale)) {
    d.rejected_ball = ball;
    d.no_grasp_reason = "ball_too_small";
    return;
  }
  d.ball = ball;
  d.ranking = rank_by_ball_clearance(d.stats, *ball, c.min_perimeter_px * d.px_scale,
                                     c.ball_clearance_factor);
  if (d.ranking.empty()) d.no_grasp_reason = "no_contour";
}

void reset(ClassicalDetection& d) {
  d.ball.reset();
  d.rejected_ball.reset();
  d.contours.clear();
  d.stats.clear();
  d.ranking.clear();
  d.no_grasp_reason.clear();
}

}  // namespace

ClassicalPlannerBase::ClassicalPlannerBase(const ClassicalConfig& config) : config_(config) {
  config_.validate();
}

PlanResult ClassicalPlannerBase::plan(const RgbdFrame& frame) {
  validate_frame(frame, name() + " planner input");
  reset(detection_);
  detection_.px_scale = image_px_scale(frame, config_);
  detect(frame);
  if (!detection_.no_grasp_reason.empty()) return PlanResult::none(detection_.no_grasp_reason);
  PlanResult result;
  const std::size_t n = std::min<std::size_t>(detection_.ranking.size(), config_.max_proposals);
  for (std::size_t i = 0; i < n; ++i) {
    const RankedContour& rc = detection_.ranking[i];
    GraspProposal p;
    p.uv_px = rc.stats.centroid_px;
    p.theta_image_rad = rc.stats.theta_image_rad;
    p.score = std::exp(-rc.cost);
    p.stamp_s = frame.stamp_s;
    result.proposals.push_back(p);
  }
  map_proposals_to_world(frame, result.proposals);
  return result;
}

// --- classical-exact: the paper's steps, as its code did them, new images every frame ---------
void ClassicalExactPlanner::detect(const RgbdFrame& frame) {
  const ClassicalConfig& c = config_;
  const double s = detection_.px_scale;
  const int k = scaled_odd_kernel(c.gaussian_kernel_px, s);
  cv::Mat blurred, grey, edges;
  cv::GaussianBlur(frame.color_bgr, blurred, cv::Size(k, k), 0);
  cv::cvtColor(blurred, grey, cv::COLOR_BGR2GRAY);
  cv::Canny(grey, edges, c.canny_low, c.canny_high);
  cv::findContours(edges, detection_.contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);

  cv::Mat ball_blurred, hsv, mask;
  std::vector<std::vector<cv::Point>> ball_contours;
  const auto ball = find_ball(frame.color_bgr, s, c, ball_blurred, hsv, mask, ball_contours);
  finish_detection(detection_, ball, c);
}

// --- classical: the same choice, fast ----------------------------------------------------------
void ClassicalPlanner::detect(const RgbdFrame& frame) {
  const ClassicalConfig& c = config_;
  const double s = detection_.px_scale;
  const int k = scaled_odd_kernel(c.gaussian_kernel_px, s);
  // The edge steps exactly as the reference does them (blur the colour image, then grey), into
  // reused buffers: the edge map and so the contours are bit-identical to classical-exact's.
  // (Grey first, then blur, would save ~0.8 ms at 1280x720 but its rounding moves a few edge
  // pixels, and the area centroid of a thin contour is sensitive to those.)
  cv::GaussianBlur(frame.color_bgr, blurred_, cv::Size(k, k), 0);
  cv::cvtColor(blurred_, grey_, cv::COLOR_BGR2GRAY);
  cv::Canny(grey_, edges_, c.canny_low, c.canny_high);
  cv::findContours(edges_, detection_.contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);

  // The ball at reduced resolution: area averaging by an integer factor does most of the median
  // blur's smoothing at a fraction of its cost.
  const int w = frame.width(), h = frame.height();
  const int f = std::max(1, w / c.ball_search_max_width_px);
  const cv::Mat* search = &frame.color_bgr;
  double fu = 1.0, fv = 1.0;
  if (f > 1) {
    const int ws = std::max(1, w / f), hs = std::max(1, h / f);
    cv::resize(frame.color_bgr, small_, cv::Size(ws, hs), 0, 0, cv::INTER_AREA);
    search = &small_;
    fu = static_cast<double>(w) / ws;
    fv = static_cast<double>(h) / hs;
  }
  auto ball =
      find_ball(*search, s / (0.5 * (fu + fv)), c, small_blur_, hsv_, mask_, ball_contours_);
  if (ball && f > 1) {
    // Pixel centres: u = (u_small + 0.5) * fu - 0.5.
    ball->centre_px = Eigen::Vector2d((ball->centre_px.x() + 0.5) * fu - 0.5,
                                      (ball->centre_px.y() + 0.5) * fv - 0.5);
    ball->radius_px *= 0.5 * (fu + fv);
  }
  finish_detection(detection_, ball, c);
}

// --- classical-depth: re-rank by height above the table ----------------------------------------
std::optional<double> table_depth_m(const cv::Mat& depth_m, double min_m, double max_m,
                                    double quantile, int min_samples, std::vector<float>& buffer,
                                    int stride_px) {
  buffer.clear();
  stride_px = std::max(1, stride_px);
  for (int r = 0; r < depth_m.rows; r += stride_px) {
    const float* row = depth_m.ptr<float>(r);
    for (int col = 0; col < depth_m.cols; col += stride_px)
      if (row[col] >= min_m && row[col] <= max_m) buffer.push_back(row[col]);
  }
  if (static_cast<int>(buffer.size()) < min_samples || buffer.empty()) return std::nullopt;
  const auto nth = buffer.begin() + static_cast<std::ptrdiff_t>(quantile * (buffer.size() - 1));
  std::nth_element(buffer.begin(), nth, buffer.end());
  return *nth;
}

std::optional<double> window_height_m(const cv::Mat& depth_m, const Eigen::Vector2d& uv_px,
                                      int half_px, double table_m, double min_m, double max_m,
                                      double quantile, int min_samples,
                                      std::vector<float>& buffer) {
  const int u = static_cast<int>(std::lround(uv_px.x())),
            v = static_cast<int>(std::lround(uv_px.y()));
  const int r0 = std::max(0, v - half_px), r1 = std::min(depth_m.rows - 1, v + half_px);
  const int c0 = std::max(0, u - half_px), c1 = std::min(depth_m.cols - 1, u + half_px);
  buffer.clear();
  for (int r = r0; r <= r1; ++r) {
    const float* row = depth_m.ptr<float>(r);
    for (int col = c0; col <= c1; ++col)
      if (row[col] >= min_m && row[col] <= max_m) buffer.push_back(row[col]);
  }
  if (static_cast<int>(buffer.size()) < min_samples || buffer.empty()) return std::nullopt;
  const auto nth = buffer.begin() + static_cast<std::ptrdiff_t>(quantile * (buffer.size() - 1));
  std::nth_element(buffer.begin(), nth, buffer.end());
  return table_m - *nth;
}

void DepthAwareClassicalPlanner::detect(const RgbdFrame& frame) {
  ClassicalPlanner::detect(frame);
  if (detection_.ranking.empty() || !frame.has_depth()) return;  // no depth: the classical ranking
  const ClassicalConfig& c = config_;
  // The table depth is a quantile of the whole image: a grid of ~40k pixels estimates it as well.
  const int stride = std::max(1, static_cast<int>(std::sqrt(frame.depth_m.total() / 40000.0)));
  const auto table =
      table_depth_m(frame.depth_m, c.depth_min_valid_m, c.depth_max_valid_m, c.depth_table_quantile,
                    c.depth_min_window_samples, samples_, stride);
  if (!table) return;  // (nearly) no readings at all: nothing to prefer
  const int half =
      std::max(1, static_cast<int>(std::lround(c.depth_window_px * detection_.px_scale)));
  for (RankedContour& rc : detection_.ranking) {
    const auto height = window_height_m(frame.depth_m, rc.stats.centroid_px, half, *table,
                                        c.depth_min_valid_m, c.depth_max_valid_m,
                                        c.depth_top_quantile, c.depth_min_window_samples, samples_);
    if (!height) continue;  // unknown height: no bonus, no penalty
    rc.height_m = std::max(0.0, *height);
    rc.cost -= c.depth_weight * std::min(1.0, *rc.height_m / c.depth_full_height_m);
  }
  std::stable_sort(detection_.ranking.begin(), detection_.ranking.end(),
                   [](const RankedContour& a, const RankedContour& b) { return a.cost < b.cost; });
}

// --- names -------------------------------------------------------------------------------------
const std::vector<std::string>& classical_planner_names() {
  static const std::vector<std::string> names{"classical", "classical-exact", "classical-depth"};
  return names;
}

std::unique_ptr<ClassicalPlannerBase> make_classical_planner(const std::string& name,
                                                             const ClassicalConfig& config) {
  if (name == "classical") return std::make_unique<ClassicalPlanner>(config);
  if (name == "classical-exact") return std::make_unique<ClassicalExactPlanner>(config);
  if (name == "classical-depth") return std::make_unique<DepthAwareClassicalPlanner>(config);
  std::string valid;
  for (const auto& n : classical_planner_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw InputError("unknown planner '" + name + "' (expected one of: " + valid + ")");
}

}  // namespace clearbag::vision
