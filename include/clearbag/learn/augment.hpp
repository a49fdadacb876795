#pragma once
/// Label-preserving augmentations of network-size frames. Each returns the image and its grasp
/// label moved together: a flip or turn of the image moves the labelled point and maps the
/// undirected angle (counter-clockwise on screen, direction (cos θ, -sin θ) in (u, v)) with it.

#include <random>

#include "clearbag/io/paper_dataset.hpp"
#include "clearbag/learn/preprocess.hpp"

namespace clearbag::learn {

/// A network-size frame with its label (pixels at 64x36, angle in degrees in [0, 180)).
struct LabelledFrame {
  NetFrame frame;
  GraspLabel label;
};

/// Mirror left-right: u -> W - 1 - u, θ -> 180° - θ.
LabelledFrame flip_horizontal(const LabelledFrame& in);
/// Mirror top-bottom: v -> H - 1 - v, θ -> 180° - θ.
LabelledFrame flip_vertical(const LabelledFrame& in);
/// Half turn about the image centre: both mirrors, θ unchanged (an undirected line).
LabelledFrame rotate_180(const LabelledFrame& in);
/// Moves the content by (du, dv) whole pixels [px]; colour at the new border repeats the edge,
/// depth there has no reading.
LabelledFrame shift(const LabelledFrame& in, int du_px, int dv_px);
/// Colour jitter: c' = clamp(((c - 128) * contrast + 128 + 255 * brightness) * gain_c), per channel
/// gain in B, G, R order. Label unchanged.
LabelledFrame color_jitter(const LabelledFrame& in, double brightness, double contrast,
                           const std::array<double, 3>& gain_bgr);
/// Marks a random `fraction` of the valid depth readings as missing. Label unchanged.
LabelledFrame depth_dropout(const LabelledFrame& in, double fraction, std::mt19937& rng);

/// One random draw of all of the above: each flip with probability 1/2 (when `flips`), a shift of
/// up to max_shift_px in each axis, brightness ±0.1, contrast 0.8..1.2, gains 0.92..1.08, and depth
/// dropout of up to 30 %. Deterministic for a given generator state.
LabelledFrame random_augment(const LabelledFrame& in, std::mt19937& rng, int max_shift_px,
                             bool flips = true);

}  // namespace clearbag::learn
