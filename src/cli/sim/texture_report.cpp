#include "sim/texture_report.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "clearbag/sim/realism.hpp"
#include "clearbag/vision/paper_camera.hpp"

namespace clearbag::cli {

cv::Mat not_mat_mask(const cv::Mat& bgr) {
  cv::Mat hsv, mat;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::inRange(hsv, cv::Scalar(60, 81, 0), cv::Scalar(100, 255, 255), mat);
  cv::Mat film = 255 - mat;
  cv::morphologyEx(film, film, cv::MORPH_OPEN, cv::Mat());
  cv::morphologyEx(film, film, cv::MORPH_CLOSE, cv::Mat());
  return film;
}

cv::Mat boundary_band(const cv::Mat& mask, int half) {
  cv::Mat dil, ero;
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, {2 * half + 1, 2 * half + 1});
  cv::dilate(mask, dil, k, {-1, -1}, 1, cv::BORDER_REPLICATE);
  cv::erode(mask, ero, k, {-1, -1}, 1, cv::BORDER_REPLICATE);
  return dil - ero;
}

int outline_band_half_px(int width_px) {
  return std::max(1, static_cast<int>(std::lround(width_px / 64.0)));
}

const char* texture_region_name(int r) {
  if (r == 0) return "all";
  return sim::colour_region_name(static_cast<sim::ColourRegion>(r - 1));
}

namespace {

// The texture regions' masks of one 8-bit BGR frame (CV_8U, 255 inside): the whole frame, then
// each ColourRegion by sim::colour_region.
std::array<cv::Mat, kTextureRegions> texture_region_masks(const cv::Mat& bgr) {
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  std::array<cv::Mat, kTextureRegions> masks;
  masks[0] = cv::Mat(bgr.size(), CV_8U, cv::Scalar(255));
  for (int r = 1; r < kTextureRegions; ++r) masks[r] = cv::Mat::zeros(bgr.size(), CV_8U);
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u)
      masks[1 + static_cast<int>(sim::colour_region(hsv.at<cv::Vec3b>(v, u)))].at<std::uint8_t>(
          v, u) = 255;
  return masks;
}

}  // namespace

void TextureSet::add(const cv::Mat& bgr, vision::ClassicalPlannerBase& planner_ref) {
  ++frames;
  const cv::Mat grey = sim::grey_levels(bgr);
  const auto masks = texture_region_masks(bgr);
  for (int r = 0; r < kTextureRegions; ++r) regions[r] += sim::texture_sums(grey, masks[r]);
  // The classical planner's own view of the frame (its blur, Canny, contours and ball).
  RgbdFrame f;
  f.color_bgr = bgr;
  f.camera_model = std::make_shared<ScaleShiftCameraModel>(
      vision::paper_camera_for_image(bgr.cols, bgr.rows, vision::PaperFrameKind::kData));
  planner_ref.plan(f);
  const auto& d = planner_ref.last_detection();
  sim::PlannerViewInput in;
  in.contours = d.contours;
  in.px_scale = d.px_scale;
  for (const auto& s : d.stats) {
    in.perimeters_px.push_back(s ? s->perimeter_px : -1.0);
    in.centroids_px.push_back(s ? s->centroid_px : Eigen::Vector2d::Zero());
  }
  if (d.ball) {
    in.has_ball = true;
    in.ball_centre_px = d.ball->centre_px;
    in.ball_radius_px = d.ball->radius_px;
  }
  in.outline_band = boundary_band(not_mat_mask(bgr), outline_band_half_px(bgr.cols));
  // The planner's edge map: its Gaussian blur (scaled to the frame) and Canny, as it runs them.
  cv::Mat g8, blurred;
  cv::cvtColor(bgr, g8, cv::COLOR_BGR2GRAY);
  const int k = vision::scaled_odd_kernel(planner_ref.config().gaussian_kernel_px, d.px_scale);
  if (k > 1)
    cv::GaussianBlur(g8, blurred, {k, k}, 0);
  else
    blurred = g8;
  cv::Canny(blurred, in.edges, planner_ref.config().canny_low, planner_ref.config().canny_high);
  planner += sim::planner_view_sums(in, planner_ref.config().min_perimeter_px);
}

void TextureSet::add_pair(const cv::Mat& bgr_a, const cv::Mat& bgr_b) {
  constexpr int kMat = 1 + static_cast<int>(sim::ColourRegion::kMat);
  cv::Mat both = texture_region_masks(bgr_a)[kMat] & texture_region_masks(bgr_b)[kMat];
  cv::erode(both, both, cv::Mat(), {-1, -1}, 1, cv::BORDER_REPLICATE);
  // BT.601 luma unrounded: cv::cvtColor's rounding to whole grey levels would quantise the median
  // absolute deviation to whole and half levels.
  auto luma = [](const cv::Mat& bgr) {
    cv::Mat f, g;
    bgr.convertTo(f, CV_32FC3);
    cv::transform(f, g, cv::Matx13f(0.114f, 0.587f, 0.299f));
    return g;
  };
  const double sd = sim::frame_noise_sd(luma(bgr_a), luma(bgr_b), both);
  if (std::isfinite(sd)) mat_noise_sd.push_back(sd);
}

namespace {

using Stat = std::function<double(const TextureSet&)>;

struct NamedStat {
  std::string name;
  Stat value;
};

std::vector<NamedStat> scalar_stats() {
  std::vector<NamedStat> out;
  for (int r = 0; r < kTextureRegions; ++r) {
    const std::string reg = texture_region_name(r);
    out.push_back({reg + ".high_band_share",
                   [r](const TextureSet& s) { return s.regions[r].high_band_share(); }});
    out.push_back({reg + ".mean_abs_laplacian",
                   [r](const TextureSet& s) { return s.regions[r].mean_abs_laplacian(); }});
  }
  out.push_back(
      {"planner.edge_density", [](const TextureSet& s) { return s.planner.edge_density(); }});
  out.push_back({"planner.long_contours_per_frame",
                 [](const TextureSet& s) { return s.planner.long_contours_per_frame(); }});
  out.push_back({"planner.mean_length_ref_px",
                 [](const TextureSet& s) { return s.planner.mean_length_ref_px(); }});
  out.push_back({"planner.mean_ball_distance_radii",
                 [](const TextureSet& s) { return s.planner.mean_ball_distance_radii(); }});
  out.push_back(
      {"planner.outline_share", [](const TextureSet& s) { return s.planner.outline_share(); }});
  // The camera noise: the median over the set's frame pairs (NaN when it has none).
  out.push_back(
      {"mat.frame_noise_sd", [](const TextureSet& s) { return sim::median(s.mat_noise_sd); }});
  out.push_back({"planner.ball_radius_ref_px",
                 [](const TextureSet& s) { return s.planner.mean_ball_radius_ref_px(); }});
  return out;
}

sim::TextureSums pooled(const std::vector<TextureSet>& sets, int region, int except = -1) {
  sim::TextureSums t;
  for (int k = 0; k < static_cast<int>(sets.size()); ++k)
    if (k != except) t += sets[k].regions[region];
  return t;
}

nlohmann::json entry(double sim, const std::vector<double>& real) {
  nlohmann::json j = {{"sim", sim}};
  if (real.empty()) return j;
  const auto [lo, hi] = std::minmax_element(real.begin(), real.end());
  j["real_min"] = *lo;
  j["real_max"] = *hi;
  j["within"] = sim >= *lo && sim <= *hi;
  return j;
}

}  // namespace

nlohmann::json texture_report(const std::vector<TextureSet>& real, const TextureSet& sim,
                              const std::vector<std::pair<std::string, TextureSet>>& parts) {
  nlohmann::json j;
  j["frames_sim"] = sim.frames;
  int real_frames = 0;
  for (const auto& s : real) real_frames += s.frames;
  j["frames_real"] = real_frames;
  j["real_sessions"] = real.size();
  int within = 0, total = 0;
  for (const auto& st : scalar_stats()) {
    const double sim_value = st.value(sim);
    if (!std::isfinite(sim_value)) continue;  // a statistic this set cannot measure
    std::vector<double> rv;
    for (const auto& s : real) {
      const double x = s.frames > 0 ? st.value(s) : std::nan("");
      if (std::isfinite(x)) rv.push_back(x);
    }
    auto e = entry(sim_value, rv);
    for (const auto& [name, set] : parts) {
      const double x = set.frames > 0 ? st.value(set) : std::nan("");
      if (std::isfinite(x)) e["sim_" + name] = x;
    }
    if (e.contains("within")) {
      ++total;
      within += e["within"].get<bool>();
    }
    j["stats"][st.name] = e;
  }
  // Orientation histograms: each real session against the others pooled, the sim against all.
  for (int r = 0; r < kTextureRegions; ++r) {
    if (real.size() < 2) break;
    std::vector<double> rv;
    for (int k = 0; k < static_cast<int>(real.size()); ++k)
      rv.push_back(sim::orientation_distance(real[k].regions[r].orientation_hist(),
                                             pooled(real, r, k).orientation_hist()));
    const auto all = pooled(real, r).orientation_hist();
    auto e = entry(sim::orientation_distance(sim.regions[r].orientation_hist(), all), rv);
    // The sim within the real range means: no farther from the real frames than a real session is.
    e["within"] = e["sim"].get<double>() <= e["real_max"].get<double>();
    for (const auto& [name, set] : parts)
      if (set.frames > 0)
        e["sim_" + name] = sim::orientation_distance(set.regions[r].orientation_hist(), all);
    ++total;
    within += e["within"].get<bool>();
    j["stats"][std::string(texture_region_name(r)) + ".orientation_distance"] = e;
  }
  if (total > 0) {
    j["within_real_range"] = within;
    j["compared"] = total;
  }
  return j;
}

std::string texture_table(const nlohmann::json& rep, const std::string& size_name) {
  std::ostringstream o;
  o << "texture at " << size_name << " (sim " << rep.value("frames_sim", 0) << " frames, real "
    << rep.value("frames_real", 0) << " frames in " << rep.value("real_sessions", 0)
    << " sessions)\n";
  o << std::fixed << std::setprecision(3);
  for (auto it = rep["stats"].begin(); it != rep["stats"].end(); ++it) {
    const auto& e = it.value();
    o << "  " << std::left << std::setw(36) << it.key() << " sim " << std::right << std::setw(8)
      << e["sim"].get<double>();
    if (e.contains("real_min"))
      o << "  real " << std::setw(8) << e["real_min"].get<double>() << " - " << std::setw(8)
        << e["real_max"].get<double>() << (e["within"].get<bool>() ? "  within" : "  OUTSIDE");
    else
      o << "  (no real frames at this size)";
    o << "\n";
  }
  if (rep.contains("compared"))
    o << "  within the real range: " << rep["within_real_range"].get<int>() << " of "
      << rep["compared"].get<int>() << "\n";
  return o.str();
}

}  // namespace clearbag::cli
