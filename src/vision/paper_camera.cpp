#include "clearbag/vision/paper_camera.hpp"

#include <string>

#include "clearbag/core/errors.hpp"

namespace clearbag::vision {

ScaleShiftCameraModel paper_camera_for_image(int w, int h, PaperFrameKind kind) {
  if (w <= 0 || h <= 0)
    throw InputError("paper_camera_for_image: image size must be positive, got " +
                     std::to_string(w) + "x" + std::to_string(h));
  if (kind == PaperFrameKind::kAuto)
    kind = (w == 64 && h == 36) ? PaperFrameKind::kData : PaperFrameKind::kFull;
  const ScaleShiftCameraModel ref = kind == PaperFrameKind::kData
                                        ? ScaleShiftCameraModel::paper_data_frame()
                                        : ScaleShiftCameraModel::paper_full_frame();
  if (w == ref.width_px() && h == ref.height_px()) return ref;
  const double s = static_cast<double>(w) / ref.width_px();
  return ScaleShiftCameraModel(ref.px_per_m() * s, Eigen::Vector2d(0.5 * w, 0.5 * h),
                               ref.p_W_centre(), w, h);
}

}  // namespace clearbag::vision
