#pragma once
/// How close simulated frames look to the real recordings: the same crop and resize as the paper's
/// data set, then colour, highlight, edge and depth statistics.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace clearbag::sim {

/// The paper's data frame from a full frame: the centre quarter (middle half of width and height),
/// resized to 64x36 with OpenCV's default bilinear interpolation (which keeps glints as speckle).
cv::Mat to_data_frame(const cv::Mat& full);

/// Statistics of a set of 64x36 frames (colour BGR uint8, depth uint16 mm).
struct FrameSetStats {
  cv::Mat hsv_hist;           ///< normalised H (30 bins) x S (32 bins) histogram, CV_32F
  double white_fraction = 0;  ///< pixels whose smallest channel is >= 220
  double edge_density = 0;    ///< Canny(100, 200) edge pixels on grey
  double depth_zero = 0;      ///< depth pixels that read 0
  int frames = 0;
};
/// Throws InputError when the lists are empty or the sizes disagree.
FrameSetStats frame_set_stats(const std::vector<cv::Mat>& color_bgr,
                              const std::vector<cv::Mat>& depth_mm);

/// Bhattacharyya distance between two sets' HSV histograms (0 same, 1 disjoint).
double hsv_bhattacharyya(const FrameSetStats& a, const FrameSetStats& b);

/// Where a 64x36 pixel belongs by its colour alone (one rule for real and simulated frames, OpenCV
/// HSV): the ball orange (H < 22 or > 172, S > 90, V > 90), the zip strip pink (H >= 150, S > 110,
/// not ball), the mat green (H 60-100, S > 80), the film everything else.
enum class ColourRegion { kMat = 0, kFilm = 1, kBall = 2, kZip = 3 };
ColourRegion colour_region(const cv::Vec3b& hsv);
const char* colour_region_name(ColourRegion r);

/// Statistics of one colour region over a set of 64x36 frames.
struct RegionStats {
  double share = 0;                              ///< the region's pixels over all pixels
  cv::Vec3d mean_bgr{0, 0, 0};                   ///< mean colour [0, 255]
  double min_p10 = 0, min_p50 = 0, min_p90 = 0;  ///< percentiles of the smallest channel [0, 255]
  double white_fraction = 0;                     ///< region pixels whose smallest channel is >= 220
  double edge_density =
      0;  ///< Canny(100, 200) edge pixels (of the whole grey frame) in the region, per region pixel
  double edge_share = 0;  ///< the region's edge pixels over all edge pixels
  cv::Mat hsv_hist;  ///< normalised H x S histogram of the region's pixels (bins as FrameSetStats)
};
/// Per ColourRegion (indexed by its value). Throws InputError when the list is empty or a frame is
/// not 8-bit BGR.
std::vector<RegionStats> region_stats(const std::vector<cv::Mat>& color_bgr);

/// Side-by-side montage: a row of sim frames over a row of real frames, each scaled by `scale`
/// (nearest neighbour).
cv::Mat montage(const std::vector<cv::Mat>& sim, const std::vector<cv::Mat>& real, int per_row,
                int scale);

}  // namespace clearbag::sim
