#pragma once
/// The paper's scale-and-shift camera model for an image of a given size.

#include <memory>

#include "clearbag/core/camera_model.hpp"

namespace clearbag::vision {

/// Which of the paper's frames an image is.
enum class PaperFrameKind {
  kAuto,  ///< 64x36 = data frame, anything else = full frame scaled to its width
  kFull,  ///< a full camera frame (1280x720 at 22 px/cm), resized to this image: scale W / 1280
  kData,  ///< a data frame (centre quarter of a full frame, resized): scale W / 640 of the full one
};

/// ScaleShiftCameraModel for a w x h image: paper_full_frame() at 1280x720, paper_data_frame() at
/// 64x36, and otherwise the full (or data) frame mapping scaled to the image, centre at
/// (w / 2, h / 2). Throws InputError for a non-positive size.
ScaleShiftCameraModel paper_camera_for_image(int width_px, int height_px,
                                             PaperFrameKind kind = PaperFrameKind::kAuto);

}  // namespace clearbag::vision
