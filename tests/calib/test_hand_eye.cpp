// The eye-to-hand solver on exact synthetic correspondences, the camera pose file, and the
// calibration in the simulated scene (small images, few poses).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "clearbag/calib/camera_pose_file.hpp"
#include "clearbag/calib/hand_eye.hpp"
#include "clearbag/core/errors.hpp"
#ifdef CLEARBAG_HAVE_ARUCO
#include "clearbag/calib/charuco.hpp"
#endif
#ifdef CLEARBAG_HAVE_CALIB_SIM
#include "clearbag/calib/sim_hand_eye.hpp"
#endif

namespace cc = clearbag::calib;
using clearbag::PinholeIntrinsics;

namespace {

Eigen::Isometry3d pose(const Eigen::Vector3d& p, const Eigen::Vector3d& rotvec) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p;
  if (rotvec.norm() > 0)
    X.linear() = Eigen::AngleAxisd(rotvec.norm(), rotvec.normalized()).toRotationMatrix();
  return X;
}

// A camera 0.8 m above and in front of the arm, looking down and back, turned about its axis.
struct Synthetic {
  PinholeIntrinsics K{900, 905, 641.5, 358.0, 1280, 720, {0.05, -0.1, 0.001, -0.0005, 0.02}};
  Eigen::Isometry3d X_WC = pose({0.9, 0.1, 0.7}, {2.6, 0.3, 0.9});
  Eigen::Isometry3d X_EB = pose({0.02, -0.01, 0.07}, {0.1, 0.2, -0.4});
  std::vector<cc::HandEyeSample> samples;

  // Views: the board at random poses in front of the camera; X_WE from them.
  explicit Synthetic(int n, double pixel_noise_px = 0.0, std::uint64_t seed = 3) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U(-1, 1);
    std::normal_distribution<double> N(0, 1);
    std::vector<Eigen::Vector3d> p_B;
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 6; ++i) p_B.emplace_back(0.025 * (i + 1), 0.025 * (j + 1), 0.0);
    while (static_cast<int>(samples.size()) < n) {
      const Eigen::Isometry3d X_CB =
          pose({0.1 * U(rng) - 0.08, 0.06 * U(rng) - 0.06, 0.45 + 0.1 * U(rng)},
               {0.5 * U(rng), 0.5 * U(rng), 0.8 * U(rng)});
      cc::HandEyeSample s;
      s.X_WE = X_WC * X_CB * X_EB.inverse();
      s.name = "view " + std::to_string(samples.size());
      for (const auto& p : p_B) {
        const Eigen::Vector3d p_C = X_CB * p;
        s.board.p_B.push_back(p);
        s.board.uv_px.push_back(K.project_normalised(p_C.head<2>() / p_C.z()) +
                                pixel_noise_px * Eigen::Vector2d(N(rng), N(rng)));
      }
      samples.push_back(s);
    }
  }
};

}  // namespace

TEST(HandEyeSolver, RecoversTheCameraAndBoardPosesFromExactCorrespondences) {
  const Synthetic syn(8);
  const cc::HandEyeResult r = cc::solve_eye_to_hand(syn.K, syn.samples);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT(cc::position_distance_m(r.X_WC, syn.X_WC), 1e-6);
  EXPECT_LT(cc::rotation_distance_rad(r.X_WC, syn.X_WC), 1e-6);
  EXPECT_LT(cc::position_distance_m(r.X_EB, syn.X_EB), 1e-6);
  EXPECT_LT(r.reprojection_rms_px, 1e-4);
  EXPECT_EQ(r.views_used, 8);
  for (const auto& v : r.views) {
    EXPECT_TRUE(v.used);
    EXPECT_LT(v.position_error_m, 1e-6);
  }
}

TEST(HandEyeSolver, PixelNoiseOfAFifthOfAPixelKeepsTheCameraWithinAMillimetre) {
  const Synthetic syn(15, 0.2);
  const cc::HandEyeResult r = cc::solve_eye_to_hand(syn.K, syn.samples);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT(cc::position_distance_m(r.X_WC, syn.X_WC), 1e-3);
  EXPECT_LT(cc::rotation_distance_rad(r.X_WC, syn.X_WC), 0.2 * M_PI / 180);
  EXPECT_LT(r.reprojection_rms_px, 1.0);
  // Refined by the reprojection error (exact arm poses here), the residual drops to the pixel
  // noise: sqrt(2) x 0.2 px per corner.
  cc::HandEyeOptions refine;
  refine.refine_reprojection = true;
  const cc::HandEyeResult rr = cc::solve_eye_to_hand(syn.K, syn.samples, refine);
  ASSERT_TRUE(rr.ok()) << rr.message;
  EXPECT_NEAR(rr.reprojection_rms_px, 0.2 * std::sqrt(2.0), 0.1);
  EXPECT_LE(rr.reprojection_rms_px, r.reprojection_rms_px);
  EXPECT_LT(cc::position_distance_m(rr.X_WC, syn.X_WC), 1e-3);
}

TEST(HandEyeSolver, AWrongArmPoseIsReportedAndLeftOut) {
  Synthetic syn(10);
  syn.samples[4].X_WE.translation() += Eigen::Vector3d(0.03, 0, 0);  // a 3 cm wrong pose entry
  const cc::HandEyeResult r = cc::solve_eye_to_hand(syn.K, syn.samples);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_FALSE(r.views[4].used);
  EXPECT_GT(r.views[4].position_error_m, 0.01);
  EXPECT_LT(cc::position_distance_m(r.X_WC, syn.X_WC), 1e-6);
}

TEST(HandEyeSolver, TooFewViewsOrOneRotationAxisIsRefusedWithAReason) {
  Synthetic syn(2);
  EXPECT_EQ(cc::solve_eye_to_hand(syn.K, syn.samples).status, cc::HandEyeStatus::kTooFewViews);
  // Every view turned about the same axis only: the rotation about it cannot be observed.
  Synthetic one(5);
  for (std::size_t i = 0; i < one.samples.size(); ++i)
    one.samples[i].X_WE.linear() =
        Eigen::AngleAxisd(0.2 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto r = cc::solve_eye_to_hand(one.K, one.samples);
  EXPECT_EQ(r.status, cc::HandEyeStatus::kDegenerate);
  EXPECT_FALSE(r.message.empty());
  one.samples[0].X_WE(0, 3) = std::nan("");
  EXPECT_THROW(cc::solve_eye_to_hand(one.K, one.samples), clearbag::InputError);
}

TEST(CameraPoseFile, WritesAndReadsBackAnyRotationIncludingRoll) {
  const auto path = std::filesystem::temp_directory_path() / "clearbag_test_camera_pose.json";
  cc::CameraPose p;
  p.X_WC = pose({0.5, -0.2, 0.8}, {2.9, -0.4, 1.3});
  p.camera_frame = "camera_color_optical_frame";
  cc::write_camera_pose_file(path.string(), p, {{"reprojection_rms_px", 0.3}});
  const cc::CameraPose q = cc::read_camera_pose_file(path.string());
  EXPECT_LT(cc::position_distance_m(p.X_WC, q.X_WC), 1e-12);
  EXPECT_LT(cc::rotation_distance_rad(p.X_WC, q.X_WC), 1e-9);
  EXPECT_EQ(q.camera_frame, "camera_color_optical_frame");
  const Eigen::Vector3d rpy = cc::rpy_from_rotation(p.X_WC.linear());
  EXPECT_LT((cc::rotation_from_rpy(rpy) - p.X_WC.linear()).norm(), 1e-12);
  std::filesystem::remove(path);
  EXPECT_THROW(cc::read_camera_pose_file(path.string()), clearbag::InputError);
}

#ifdef CLEARBAG_HAVE_ARUCO
TEST(Charuco, FindsTheCornersOfTheDrawnBoardAtTheirPositions) {
  const cc::CharucoBoardSpec spec;
  const cv::Mat img = cc::draw_charuco_board(spec, 100);
  cv::Mat padded;
  cv::copyMakeBorder(img, padded, 40, 40, 40, 40, cv::BORDER_CONSTANT, cv::Scalar(255));
  PinholeIntrinsics K{1000,        1000, padded.cols / 2.0, padded.rows / 2.0, padded.cols,
                      padded.rows, {}};
  const auto obs = cc::detect_charuco(padded, spec, K);
  ASSERT_TRUE(obs);
  EXPECT_EQ(obs->p_B.size(), static_cast<std::size_t>((spec.squares_x - 1) * (spec.squares_y - 1)));
  // 100 px per square, 40 px margin: a corner at (x, y) m in B is at 39.5 + x / square * 100 px
  // (pixel centres at integers: the drawn edge between pixels 39 and 40 is at 39.5).
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < obs->p_B.size(); ++i) {
    const Eigen::Vector2d expect =
        Eigen::Vector2d::Constant(40 - 0.5) + obs->p_B[i].head<2>() / spec.square_m * 100;
    EXPECT_LT((obs->uv_px[i] - expect).norm(), 0.15) << i;
    mean += (obs->uv_px[i] - expect) / obs->p_B.size();
  }
  EXPECT_LT(mean.norm(), 0.05);
  EXPECT_FALSE(cc::detect_charuco(cv::Mat(100, 100, CV_8UC3, cv::Scalar(128, 128, 128)), spec, K));
}
#endif

#ifdef CLEARBAG_HAVE_CALIB_SIM
TEST(SimHandEye, CalibrationRecoversTheUnknownCameraPoseFromRenderedViews) {
  cc::SimHandEyeConfig cfg;
  cfg.poses = 8;
  cfg.width_px = 640;
  cfg.height_px = 360;
  cfg.seed = 5;
  const cc::SimHandEyeViews v = cc::render_hand_eye_views(cfg);
  ASSERT_EQ(v.images.size(), 8u);
  std::vector<cc::HandEyeSample> samples;
  for (std::size_t i = 0; i < v.images.size(); ++i) {
    const auto obs = cc::detect_charuco(v.images[i], cfg.board, v.K);
    if (!obs) continue;
    samples.push_back({v.X_WE[i], *obs, "view " + std::to_string(i)});
  }
  ASSERT_GE(samples.size(), 6u);
  const cc::HandEyeResult r = cc::solve_eye_to_hand(v.K, samples);
  ASSERT_TRUE(r.ok()) << r.message;
  // The offset the calibration had to find is centimetres and degrees.
  EXPECT_GT(cc::position_distance_m(v.X_WC_true, v.X_WC_nominal), 0.01);
  EXPECT_LT(cc::position_distance_m(r.X_WC, v.X_WC_true), 0.005);
  EXPECT_LT(cc::rotation_distance_rad(r.X_WC, v.X_WC_true), 0.5 * M_PI / 180);
  EXPECT_LT(r.reprojection_rms_px, 1.0);
}
#endif
