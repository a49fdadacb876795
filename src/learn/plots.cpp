// Pictures drawn with OpenCV: the training curve and the contact sheet.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/angles.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/io/image_io.hpp"
#include "clearbag/learn/evaluate.hpp"
#include "clearbag/learn/trainer.hpp"

namespace clearbag::learn {

void write_curve_png(const std::string& path, const std::vector<EpochRecord>& curve,
                     const std::string& title) {
  const int W = 800, H = 500, L = 70, R = 20, T = 40, B = 50;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& r : curve)
    for (double v : {r.train_loss, r.val_loss})
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (hi - lo < 1e-9) hi = lo + 1e-9;
  const double pad = 0.05 * (hi - lo);
  lo -= pad;
  hi += pad;
  const int n = std::max<int>(1, int(curve.size()));
  auto X = [&](double e) { return int(L + (W - L - R) * (n > 1 ? (e - 1) / (n - 1) : 0.5)); };
  auto Y = [&](double v) { return int(T + (H - T - B) * (hi - v) / (hi - lo)); };
  cv::rectangle(img, {L, T}, {W - R, H - B}, cv::Scalar(0, 0, 0), 1);
  for (int k = 0; k <= 4; ++k) {
    const double v = lo + (hi - lo) * k / 4;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    cv::putText(img, buf, {5, Y(v) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    cv::line(img, {L, Y(v)}, {W - R, Y(v)}, cv::Scalar(225, 225, 225), 1);
  }
  for (int k = 0; k <= 4; ++k) {
    const int e = 1 + (n - 1) * k / 4;
    cv::putText(img, std::to_string(e), {X(e) - 8, H - B + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::putText(img, "epoch", {W / 2 - 20, H - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, title, {L, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  auto draw = [&](auto get, cv::Scalar colour) {
    for (std::size_t i = 1; i < curve.size(); ++i) {
      const double a = get(curve[i - 1]), b = get(curve[i]);
      if (std::isfinite(a) && std::isfinite(b))
        cv::line(img, {X(curve[i - 1].epoch), Y(a)}, {X(curve[i].epoch), Y(b)}, colour, 2,
                 cv::LINE_AA);
    }
  };
  draw([](const EpochRecord& r) { return r.train_loss; }, cv::Scalar(200, 80, 0));
  draw([](const EpochRecord& r) { return r.val_loss; }, cv::Scalar(0, 100, 230));
  // Best validation epoch.
  int best = -1;
  for (std::size_t i = 0; i < curve.size(); ++i)
    if (std::isfinite(curve[i].val_loss) && (best < 0 || curve[i].val_loss < curve[best].val_loss))
      best = int(i);
  if (best >= 0)
    cv::circle(img, {X(curve[best].epoch), Y(curve[best].val_loss)}, 5, cv::Scalar(0, 0, 200), 2,
               cv::LINE_AA);
  cv::putText(img, "train loss", {W - 200, T + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(200, 80, 0), 1, cv::LINE_AA);
  cv::putText(img, "validation loss (o = kept)", {W - 200, T + 40}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 100, 230), 1, cv::LINE_AA);
  write_image(path, img);
}

namespace {
void draw_grasp(cv::Mat& img, double u, double v, double theta_rad, int scale, cv::Scalar colour,
                int thickness) {
  const double cx = (u + 0.5) * scale, cy = (v + 0.5) * scale, half = 3.0 * scale;
  const double du = std::cos(theta_rad) * half, dv = -std::sin(theta_rad) * half;  // CCW on screen
  cv::line(img, cv::Point2d(cx - du, cy - dv), cv::Point2d(cx + du, cy + dv), colour, thickness,
           cv::LINE_AA);
  cv::circle(img, cv::Point2d(cx, cy), std::max(2, scale / 2), colour, thickness, cv::LINE_AA);
}
}  // namespace

void write_contact_sheet(const std::string& path, const LabelledSet& set, const Predictions& pred,
                         int columns, int scale, std::size_t max_frames) {
  const std::size_t n = std::min({set.frames.size(), pred.size(), max_frames});
  if (n == 0) throw InputError(path + ": no frames to draw on the contact sheet");
  const int tw = kNetWidth * scale, th = kNetHeight * scale, gap = 4;
  const int cols = std::max(1, std::min<int>(columns, int(n)));
  const int rows = int((n + cols - 1) / cols);
  cv::Mat sheet(rows * (th + gap) + gap + 24, cols * (tw + gap) + gap, CV_8UC3,
                cv::Scalar(40, 40, 40));
  cv::putText(sheet, "green: label   red: best prediction   orange: 2nd and 3rd", {gap, 17},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  for (std::size_t i = 0; i < n; ++i) {
    cv::Mat tile;
    cv::resize(set.frames[i].color_bgr, tile, cv::Size(tw, th), 0, 0, cv::INTER_NEAREST);
    const GraspLabel& l = set.labels[i];
    for (std::size_t j = std::min<std::size_t>(3, pred[i].size()); j-- > 0;) {
      const auto& p = pred[i][j];
      draw_grasp(tile, p.uv_px.x(), p.uv_px.y(), p.theta_image_rad, scale,
                 j == 0 ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 165, 255), j == 0 ? 2 : 1);
    }
    draw_grasp(tile, l.u_px, l.v_px, deg_to_rad(l.theta_deg), scale, cv::Scalar(0, 220, 0), 2);
    const int r = int(i) / cols, c = int(i) % cols;
    tile.copyTo(sheet(cv::Rect(gap + c * (tw + gap), 24 + gap + r * (th + gap), tw, th)));
  }
  write_image(path, sheet);
}

}  // namespace clearbag::learn
