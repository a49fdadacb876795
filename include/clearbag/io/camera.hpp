#pragma once
/// The camera interface: where a RealSense, a simulated camera or a file reader plugs in.

#include <memory>
#include <optional>
#include <string>

#include "clearbag/io/rgbd_frame.hpp"

namespace clearbag {

/// A source of RGB-D frames, one at a time.
class Camera {
 public:
  virtual ~Camera() = default;
  /// The next frame, or nullopt when none is available (stream ended, camera stopped).
  virtual std::optional<RgbdFrame> next_frame() = 0;
  /// A short name for logs.
  virtual std::string name() const = 0;
};

}  // namespace clearbag
