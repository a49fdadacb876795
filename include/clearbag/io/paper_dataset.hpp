#pragma once
/// The paper's data set format: per session K, rgb_frames_K.npy (N, H, W, 3) uint8 BGR,
/// depth_frames_K.npy (N, H, W) uint16 millimetres (0 = no reading), grasp_targets_K.npy (N, 3)
/// float64 (x px, y px, theta in degrees, counter-clockwise on screen, undirected). A data set is a
/// folder of sessions. Frames are normally 64x36 (the centre quarter of a 1280x720 frame, resized).

#include <optional>
#include <string>
#include <vector>

#include "clearbag/io/rgbd_frame.hpp"

namespace clearbag {

/// A human (or sim-verified) grasp label in the pixels of the frame it belongs to.
struct GraspLabel {
  double u_px = 0.0;       ///< x pixel
  double v_px = 0.0;       ///< y pixel (may fall slightly outside the frame)
  double theta_deg = 0.0;  ///< undirected line angle, counter-clockwise on screen [deg]
};

/// One session: frames and their labels (labels may be absent for unlabelled recordings).
struct Session {
  int index = 0;
  std::vector<RgbdFrame> frames;
  std::vector<GraspLabel> labels;  ///< same length as frames, or empty
};

/// The largest session index a file name or an index list may hold.
inline constexpr int kMaxSessionIndex = 100000;

/// The session indices K present in dir (those with an rgb_frames_K.npy), sorted. Throws
/// InputError naming the file when a K is larger than kMaxSessionIndex.
std::vector<int> list_sessions(const std::string& dir);

/// Reads session K. Throws InputError naming the file when a file is missing (labels are optional
/// when require_labels is false), has the wrong dtype or shape, the frame counts disagree, the
/// session is empty, or a label is not finite.
Session read_session(const std::string& dir, int index, bool require_labels = true);

/// Reads the given sessions (all of them when `indices` is empty).
std::vector<Session> read_sessions(const std::string& dir, const std::vector<int>& indices = {},
                                   bool require_labels = true);

/// Writes session K into dir (creating it). All frames must have the same size; depth is written
/// in millimetres. Labels are written when present.
void write_session(const std::string& dir, const Session& session);

/// Parses "0-6", "7,8", "0-2,5" into a sorted list of indices; throws InputError on bad text or
/// an index larger than kMaxSessionIndex.
std::vector<int> parse_index_list(const std::string& text);

}  // namespace clearbag
