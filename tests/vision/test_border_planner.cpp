// The border planner on synthetic frames: a rectangular bag of pale film with a bright seal drawn
// onto the synthetic mat (known sides), the ball inside near one side.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "clearbag/core/camera_model.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/vision/border_planner.hpp"
#include "clearbag/vision/synthetic.hpp"
#include "common/test_util.hpp"

using namespace clearbag;
using namespace clearbag::vision;

namespace {

struct Bag {
  Eigen::Vector2d centre_px{700.0, 380.0};
  double width_px = 400.0, height_px = 440.0;  // 18 x 20 cm at 22 px/cm
  double angle_rad = 0.35;                     // rotation on screen
  std::vector<Eigen::Vector2d> corners() const {
    const Eigen::Vector2d ex(std::cos(angle_rad), std::sin(angle_rad)),
        ey(-std::sin(angle_rad), std::cos(angle_rad));
    return {centre_px - 0.5 * width_px * ex - 0.5 * height_px * ey,
            centre_px + 0.5 * width_px * ex - 0.5 * height_px * ey,
            centre_px + 0.5 * width_px * ex + 0.5 * height_px * ey,
            centre_px - 0.5 * width_px * ex + 0.5 * height_px * ey};
  }
  /// The corners rounded to pixels, for OpenCV's drawing.
  std::vector<cv::Point> polygon() const {
    std::vector<cv::Point> poly;
    for (const auto& c : corners())
      poly.emplace_back(int(std::lround(c.x())), int(std::lround(c.y())));
    return poly;
  }
};

// The synthetic mat and ball, plus the bag: pale translucent film and a 1 cm bright seal band.
RgbdFrame bag_frame(const Bag& bag, const Eigen::Vector2d& ball_px, double scale = 1.0) {
  SyntheticScene s;
  s.creases.clear();
  s.draw_film = false;
  s.ball_centre_px = ball_px;
  RgbdFrame f = draw_synthetic_frame(s);
  const std::vector<cv::Point> poly = bag.polygon();
  cv::Mat film = f.color_bgr.clone();
  cv::fillConvexPoly(film, poly, cv::Scalar(205, 200, 200), cv::LINE_AA);
  cv::addWeighted(f.color_bgr, 0.45, film, 0.55, 0.0, film);
  cv::polylines(film, std::vector<std::vector<cv::Point>>{poly}, true, cv::Scalar(235, 235, 235),
                22, cv::LINE_AA);
  // the ball stays on top (it is inside the bag, seen through the film)
  const cv::Point bc(int(std::lround(ball_px.x())), int(std::lround(ball_px.y())));
  cv::circle(film, bc, 45, cv::Scalar(20, 110, 250), cv::FILLED, cv::LINE_AA);
  f.color_bgr = film;
  if (scale != 1.0) {
    cv::resize(f.color_bgr, f.color_bgr, {}, scale, scale, cv::INTER_AREA);
    cv::resize(f.depth_m, f.depth_m, f.color_bgr.size(), 0, 0, cv::INTER_NEAREST);
  }
  return f;
}

// Distance from p to the segment ab and the index of the nearest side.
std::pair<double, int> nearest_side(const std::vector<Eigen::Vector2d>& c,
                                    const Eigen::Vector2d& p) {
  double best = 1e9;
  int side = -1;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d a = c[k], b = c[(k + 1) % 4];
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    const double d = (a + t * (b - a) - p).norm();
    if (d < best) best = d, side = k;
  }
  return {best, side};
}

// Undirected angle difference in [0, pi/2].
double line_angle_diff(double a, double b) {
  double d = std::fmod(std::abs(a - b), M_PI);
  return std::min(d, M_PI - d);
}

}  // namespace

TEST(BorderPlanner, GraspsAcrossTheSealAwayFromTheBall) {
  const Bag bag;
  const auto c = bag.corners();
  // The ball near side 0 (the top side, between corners 0 and 1).
  const Eigen::Vector2d ball = 0.5 * (c[0] + c[1]) + 0.25 * (bag.centre_px - 0.5 * (c[0] + c[1]));
  RgbdFrame f = bag_frame(bag, ball);
  BorderPlanner planner;
  const PlanResult r = planner.plan(f);
  ASSERT_TRUE(r.found()) << r.no_grasp_reason;
  const auto& best = r.best();
  const auto [dist_px, side] = nearest_side(c, best.uv_px);
  // On the seal band (22 px wide, centred on the polygon): the outline is 11 px outside the
  // polygon and the aim inset_m inside the outline, within 2.5 mm.
  const double inset_px = planner.config().inset_m * 2200.0;
  EXPECT_NEAR(dist_px, std::abs(11.0 - inset_px), 5.5) << "best at " << best.uv_px.transpose();
  EXPECT_NE(side, 0) << "the side beside the ball";
  // Along that side (the line to pinch), on screen counter-clockwise from u.
  const Eigen::Vector2d e = c[(side + 1) % 4] - c[side];
  EXPECT_LT(line_angle_diff(best.theta_image_rad, std::atan2(-e.y(), e.x())), 0.1);
  // Away from the corners: at least 4 cm from each.
  for (const auto& k : c) EXPECT_GT((best.uv_px - k).norm(), 88.0);
  // Ranked, scored, separated.
  for (std::size_t i = 1; i < r.proposals.size(); ++i) {
    EXPECT_LE(*r.proposals[i].score, *r.proposals[i - 1].score);
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_GE((r.proposals[i].uv_px - r.proposals[j].uv_px).norm(),
                planner.config().min_separation_m * 2200.0 - 1.0);
  }
  EXPECT_GT(*best.score, 0.0);
  EXPECT_LE(*best.score, 1.0);
  ASSERT_TRUE(planner.last_detection().ball_uvr_px);
  EXPECT_NEAR(planner.last_detection().ball_uvr_px->x(), ball.x(), 4.0);
}

TEST(BorderPlanner, MapsProposalsThroughTheCameraModel) {
  const Bag bag;
  RgbdFrame f = bag_frame(bag, bag.centre_px);
  const auto cam =
      std::make_shared<ScaleShiftCameraModel>(ScaleShiftCameraModel::paper_full_frame());
  f.camera_model = cam;
  BorderPlanner planner;
  const PlanResult r = planner.plan(f);
  ASSERT_TRUE(r.found()) << r.no_grasp_reason;
  for (const auto& p : r.proposals) {
    ASSERT_TRUE(p.pose);
    const auto q = cam->pixel_to_world(p.uv_px);
    ASSERT_TRUE(q);
    EXPECT_NEAR((p.pose->p_WG - *q).head<2>().norm(), 0.0, 1e-9);
    EXPECT_NEAR(p.pose->p_WG.z(), cam->grasp_z_m(), 1e-12);
    EXPECT_LT(
        line_angle_diff(p.pose->theta_rad, cam->image_angle_to_yaw(p.uv_px, p.theta_image_rad)),
        1e-9);
  }
}

// The paper's 64x36 data frames (scale 0.1 with their camera model): still on the border.
TEST(BorderPlanner, WorksOnThePapersSmallDataFrames) {
  const Bag bag;
  const auto c = bag.corners();
  const Eigen::Vector2d ball = bag.centre_px;
  RgbdFrame f = bag_frame(bag, ball, 0.2);  // 256x144 at 4.4 px/cm
  f.camera_model = std::make_shared<ScaleShiftCameraModel>(
      4400.0 * 0.1, Eigen::Vector2d(127.5, 71.5), Eigen::Vector3d(0.545, 0.086, -0.015), 256, 144);
  BorderPlanner planner;
  const PlanResult r = planner.plan(f);
  ASSERT_TRUE(r.found()) << r.no_grasp_reason;
  std::vector<Eigen::Vector2d> small;
  for (const auto& k : c) small.push_back(0.2 * k);
  const auto [dist_px, side] = nearest_side(small, r.best().uv_px);
  EXPECT_LT(dist_px, 0.2 * (planner.config().inset_m * 2200.0 + 15.0));
  (void)side;
}

TEST(BorderPlanner, NoMatOrNoBagIsNoGraspWithAReason) {
  RgbdFrame grey;
  grey.color_bgr = cv::Mat(720, 1280, CV_8UC3, cv::Scalar(128, 128, 128));
  BorderPlanner planner;
  auto r = planner.plan(grey);
  EXPECT_FALSE(r.found());
  EXPECT_EQ(r.no_grasp_reason, "no_mat");
  SyntheticScene s;
  s.creases.clear();
  s.draw_film = false;
  s.draw_ball = false;
  r = planner.plan(draw_synthetic_frame(s));  // the bare mat
  EXPECT_FALSE(r.found());
  EXPECT_EQ(r.no_grasp_reason, "no_bag");
  RgbdFrame empty;
  EXPECT_THROW(planner.plan(empty), InputError);
}

TEST(BorderPlanner, RejectsABadConfigNamingTheField) {
  BorderConfig c;
  c.inset_m = -0.01;
  {
    const std::string msg = clearbag::test::config_error([&] { BorderPlanner p(c); });
    EXPECT_NE(msg.find("inset_m"), std::string::npos) << "no ConfigError naming it: " << msg;
  }
}

TEST(BorderConfig, JsonRoundTripAndErrorsNameTheKey) {
  BorderConfig c;
  c.inset_m = 0.004;
  c.classical.ball_min_radius_px = 12.0;
  const BorderConfig back = border_config_from_json(to_json(c));
  EXPECT_EQ(back.inset_m, 0.004);
  EXPECT_EQ(back.classical.ball_min_radius_px, 12.0);
  EXPECT_EQ(to_json(back), to_json(c));
  EXPECT_EQ(border_config_from_json(nlohmann::json::object()).chord_m, BorderConfig{}.chord_m);
  for (const auto& bad : {nlohmann::json{{"no_such_key", 1}}, nlohmann::json{{"chord_m", "long"}},
                          nlohmann::json{{"chord_m", -1.0}}}) {
    const std::string msg = clearbag::test::config_error([&] { border_config_from_json(bad); });
    EXPECT_NE(msg.find(bad.begin().key()), std::string::npos)
        << "no ConfigError naming the key of " << bad.dump() << ": " << msg;
  }
}

namespace {

// A bag like bag_frame's, shaded as the simulator shades film: hazy film whose haze fades toward
// a true seal (the clear flat flange, `rim_px` wide), and along side `fold_side` hazy to its edge
// (the outline there is a fold of the bag, the seal folded over or under it). No bright band.
RgbdFrame flange_frame(const Bag& bag, const Eigen::Vector2d& ball_px, int fold_side,
                       double rim_px = 26.0) {
  SyntheticScene s;
  s.creases.clear();
  s.draw_film = false;
  s.ball_centre_px = ball_px;
  RgbdFrame f = draw_synthetic_frame(s);
  const auto c = bag.corners();
  const std::vector<cv::Point> poly = bag.polygon();
  // Haze per pixel: 0.65 inside, falling to 0.4 at the polygon over rim_px (still film, not mat,
  // to the colour rule), except near the fold.
  cv::Mat inside = cv::Mat::zeros(f.color_bgr.size(), CV_8UC1);
  cv::fillConvexPoly(inside, poly, 255);
  cv::Mat dist;
  cv::distanceTransform(inside, dist, cv::DIST_L2, 3);
  const Eigen::Vector2d a = c[fold_side], b = c[(fold_side + 1) % 4];
  const cv::Vec3f tint(205, 200, 200);
  for (int v = 0; v < f.color_bgr.rows; ++v) {
    for (int u = 0; u < f.color_bgr.cols; ++u) {
      if (!inside.at<std::uint8_t>(v, u)) continue;
      const Eigen::Vector2d p(u, v);
      const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      const bool near_fold = (a + t * (b - a) - p).norm() <= dist.at<float>(v, u) + 0.5;
      const double rim = near_fold ? 1.0 : std::min(1.0, dist.at<float>(v, u) / rim_px);
      const double haze = 0.4 + 0.25 * rim;
      cv::Vec3b& px = f.color_bgr.at<cv::Vec3b>(v, u);
      for (int ch = 0; ch < 3; ++ch)
        px[ch] = cv::saturate_cast<std::uint8_t>((1 - haze) * px[ch] + haze * tint[ch]);
    }
  }
  const cv::Point bc(int(std::lround(ball_px.x())), int(std::lround(ball_px.y())));
  cv::circle(f.color_bgr, bc, 45, cv::Scalar(20, 110, 250), cv::FILLED, cv::LINE_AA);
  return f;
}

}  // namespace

// The clarity test: a fold that the old score preferred (the side farthest from the ball) loses
// to a seal with a clear flange; with the test off (clarity_full = 0) the fold wins.
TEST(BorderPlanner, PrefersASealWithAClearFlangeOverAHazyFold) {
  const Bag bag;
  const auto c = bag.corners();
  const Eigen::Vector2d ball = 0.5 * (c[0] + c[1]) + 0.25 * (bag.centre_px - 0.5 * (c[0] + c[1]));
  const int fold = 2;  // the side opposite the ball: the farthest, preferred without the test
  const RgbdFrame f = flange_frame(bag, ball, fold);
  BorderConfig off;
  off.clarity_full = 0.0;
  BorderPlanner without(off);
  const PlanResult r0 = without.plan(f);
  ASSERT_TRUE(r0.found()) << r0.no_grasp_reason;
  EXPECT_EQ(nearest_side(c, r0.best().uv_px).second, fold) << "without the test the far side wins";
  BorderPlanner planner;
  const PlanResult r = planner.plan(f);
  ASSERT_TRUE(r.found()) << r.no_grasp_reason;
  const auto [dist_px, side] = nearest_side(c, r.best().uv_px);
  EXPECT_NE(side, fold) << "best at " << r.best().uv_px.transpose();
  EXPECT_NE(side, 0) << "the side beside the ball";
  EXPECT_LT(dist_px, 22.0);  // on that side's outline (1 cm)
  // The measured clarity: about 0 on the fold, higher on the seals (at mid-side samples).
  const auto& d = planner.last_detection();
  double fold_c = std::nan(""), seal_c = std::nan("");
  for (std::size_t i = 0; i < d.outline_px.size(); ++i) {
    const Eigen::Vector2d q(d.outline_px[i].x, d.outline_px[i].y);
    const auto [dq, sq] = nearest_side(c, q);
    const Eigen::Vector2d mid = 0.5 * (c[sq] + c[(sq + 1) % 4]);
    if ((q - mid).norm() > 40.0 || !std::isfinite(d.flange_clarity[i])) continue;
    if (sq == fold) fold_c = d.flange_clarity[i];
    if (sq == (fold + 1) % 4) seal_c = d.flange_clarity[i];
  }
  ASSERT_TRUE(std::isfinite(fold_c) && std::isfinite(seal_c));
  EXPECT_LT(std::abs(fold_c), 0.05);
  EXPECT_GT(seal_c, fold_c + 0.08);
}

TEST(BorderPlanner, ClarityTermIsLinearFromTheFloorToOne) {
  BorderConfig c;
  c.clarity_full = 0.4;
  c.clarity_floor = 0.1;
  EXPECT_DOUBLE_EQ(clarity_term(-0.3, c), 0.1);
  EXPECT_DOUBLE_EQ(clarity_term(0.0, c), 0.1);
  EXPECT_DOUBLE_EQ(clarity_term(0.2, c), 0.55);
  EXPECT_DOUBLE_EQ(clarity_term(0.4, c), 1.0);
  EXPECT_DOUBLE_EQ(clarity_term(0.9, c), 1.0);
  EXPECT_DOUBLE_EQ(clarity_term(std::nan(""), c), 1.0);  // not measured: no change
  c.clarity_full = 0.0;
  EXPECT_DOUBLE_EQ(clarity_term(-0.3, c), 1.0);  // off
}

// A raised seal under a camera looking straight down: the film along the outline reads 3 cm
// nearer than the mat beside it and the film farther in. The proposal goes through the film
// band's depth (depth_band_m), not the window's mixed median.
TEST(BorderPlanner, MapsARaisedSealThroughTheFilmDepthAtTheOutline) {
  const Bag bag;
  RgbdFrame f = bag_frame(bag, bag.centre_px);
  PinholeIntrinsics K{2200 * 0.5, 2200 * 0.5, 639.5, 359.5, 1280, 720};
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // looking down, image v along -y_W
  X_WC.translation() = Eigen::Vector3d(0.5, 0.0, 0.5);
  const auto cam = std::make_shared<PinholeCameraModel>(K, X_WC, 0.0);
  f.camera_model = cam;
  const float table = 0.5f, seal = 0.47f;
  f.depth_m = cv::Mat(720, 1280, CV_32FC1, cv::Scalar(table));
  const std::vector<cv::Point> poly = bag.polygon();
  // The seal band (the film 0-11 px inside the outline, which is 11 px outside the polygon, and
  // a few px of mat beyond it) reads nearer; the rest of the mat and the film farther in read
  // the table.
  cv::polylines(f.depth_m, std::vector<std::vector<cv::Point>>{poly}, true, cv::Scalar(seal), 30);
  BorderPlanner planner;
  const PlanResult r = planner.plan(f);
  ASSERT_TRUE(r.found()) << r.no_grasp_reason;
  for (const auto& p : r.proposals) {
    ASSERT_TRUE(p.pose);
    const auto q = cam->pixel_to_world(p.uv_px, seal);
    ASSERT_TRUE(q);
    EXPECT_NEAR((p.pose->p_WG - *q).head<2>().norm(), 0.0, 1e-6) << "at " << p.uv_px.transpose();
  }
  BorderConfig all;
  all.depth_band_m = 0.0;          // every reading in the window: the table's dominates
  all.lying_seal_height_m = -1.0;  // (else the seal is kept 1.5 mm above the table it reads)
  BorderPlanner mixed(all);
  const PlanResult rm = mixed.plan(f);
  ASSERT_TRUE(rm.found());
  const auto q = cam->pixel_to_world(rm.best().uv_px, table);
  EXPECT_NEAR((rm.best().pose->p_WG - *q).head<2>().norm(), 0.0, 1e-6);
  EXPECT_GT((rm.best().pose->p_WG - *cam->pixel_to_world(rm.best().uv_px, seal)).head<2>().norm(),
            1e-3);
}

// A tilted camera (30 degrees, the real setup's) over a flat bag: the depth has returns on the mat
// only, as on the far side of the simulated and real bags.
TEST(BorderPlanner, MapsASealWithoutFilmDepthOntoTheMatNotTheGraspPlane) {
  const Bag bag;
  RgbdFrame f = bag_frame(bag, bag.centre_px);
  const Eigen::Vector3d c(0.545, 0.086, 0.0);  // table point under the image centre
  const double tilt = M_PI / 6, dist = 0.45, table_z = -0.028, grasp_z = -0.015;
  const Eigen::Vector3d eye = Eigen::Vector3d(c.x(), c.y(), table_z) +
                              dist * Eigen::Vector3d(0, -std::sin(tilt), std::cos(tilt));
  const auto cam = std::make_shared<PinholeCameraModel>(
      PinholeIntrinsics{1100, 1100, 639.5, 359.5, 1280, 720},
      look_at(eye, Eigen::Vector3d(c.x(), c.y(), table_z)), grasp_z);
  f.camera_model = cam;
  // The table's depth at every mat pixel (the film reads nothing).
  cv::Mat mat_mask(720, 1280, CV_8U, cv::Scalar(255));
  cv::fillConvexPoly(mat_mask, bag.polygon(), 0);
  cv::erode(mat_mask, mat_mask,
            cv::getStructuringElement(cv::MORPH_RECT, {41, 41}));  // clear of the seal band
  f.depth_m = cv::Mat(720, 1280, CV_32FC1, cv::Scalar(0.0f));
  for (int v = 0; v < 720; ++v)
    for (int u = 0; u < 1280; ++u)
      if (mat_mask.at<std::uint8_t>(v, u))
        f.depth_m.at<float>(v, u) =
            static_cast<float>(cam->depth_of(*cam->pixel_to_plane(Eigen::Vector2d(u, v), table_z)));
  BorderPlanner planner;
  const PlanResult r = planner.plan(f);
  ASSERT_TRUE(r.found()) << r.no_grasp_reason;
  ASSERT_TRUE(planner.last_detection().mat_z_m);
  EXPECT_NEAR(*planner.last_detection().mat_z_m, table_z, 1e-6);
  const double lying_z = table_z + planner.config().lying_seal_height_m;
  for (const auto& p : r.proposals) {
    ASSERT_TRUE(p.pose);
    EXPECT_NEAR((p.pose->p_WG - *cam->pixel_to_plane(p.uv_px, lying_z)).head<2>().norm(), 0.0, 1e-6)
        << "at " << p.uv_px.transpose();
    EXPECT_NEAR(p.pose->p_WG.z(), grasp_z, 1e-12);  // the grasp height is the executor's, unchanged
  }
  // Off: the grasp plane, ~7 mm toward the camera on this tilted view (what the trials missed by).
  BorderConfig off;
  off.lying_seal_height_m = -1.0;
  BorderPlanner old(off);
  const PlanResult ro = old.plan(f);
  ASSERT_TRUE(ro.found());
  EXPECT_FALSE(old.last_detection().mat_z_m);
  const Eigen::Vector2d uv = ro.best().uv_px;
  EXPECT_NEAR((ro.best().pose->p_WG - *cam->pixel_to_world(uv)).head<2>().norm(), 0.0, 1e-6);
  EXPECT_GT((*cam->pixel_to_world(uv) - *cam->pixel_to_plane(uv, lying_z)).head<2>().norm(), 0.005);
  // Too few mat readings for a height: the grasp plane too.
  BorderConfig strict;
  strict.mat_depth_min_samples = 10'000'000;
  BorderPlanner few(strict);
  const PlanResult rf = few.plan(f);
  ASSERT_TRUE(rf.found());
  EXPECT_FALSE(few.last_detection().mat_z_m);
  EXPECT_NEAR((rf.best().pose->p_WG - *cam->pixel_to_world(rf.best().uv_px)).head<2>().norm(), 0.0,
              1e-6);
}

TEST(BorderPlanner, NeverMapsASealBelowTheMat) {
  const Bag bag;
  RgbdFrame f = bag_frame(bag, bag.centre_px);
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // looking down
  X_WC.translation() = Eigen::Vector3d(0.5, 0.0, 0.5);
  const auto cam = std::make_shared<PinholeCameraModel>(
      PinholeIntrinsics{1100, 1100, 639.5, 359.5, 1280, 720}, X_WC, 0.0);
  f.camera_model = cam;
  // The mat reads the table (z = 0); the film at the outline reads 2 cm below it (noise).
  f.depth_m = cv::Mat(720, 1280, CV_32FC1, cv::Scalar(0.5f));
  const std::vector<cv::Point> poly = bag.polygon();
  cv::polylines(f.depth_m, std::vector<std::vector<cv::Point>>{poly}, true, cv::Scalar(0.52), 30);
  BorderPlanner planner;
  const PlanResult r = planner.plan(f);
  ASSERT_TRUE(r.found()) << r.no_grasp_reason;
  const double lying_z = planner.config().lying_seal_height_m;
  for (const auto& p : r.proposals)
    EXPECT_NEAR((p.pose->p_WG - *cam->pixel_to_plane(p.uv_px, lying_z)).head<2>().norm(), 0.0,
                1e-6);
}
