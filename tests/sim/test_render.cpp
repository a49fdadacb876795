// Tests of the simulated RGB-D camera: sizes, units, value ranges, agreement of MuJoCo's camera
// with the pinhole model handed to planners, and the realism statistics.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "clearbag/core/errors.hpp"
#include "clearbag/sim/camera_setup.hpp"
#include "clearbag/sim/realism.hpp"
#include "clearbag/sim/renderer.hpp"
#include "clearbag/sim/sim_camera.hpp"

namespace clearbag::sim {
namespace {

TEST(SimRenderer, FrameHasTheRealCamerasSizeUnitsAndRanges) {
  SimConfig c;
  c.bag = BagState::kFlat;
  c.seed = 1;
  World w(c);
  ASSERT_TRUE(w.prepare());
  std::unique_ptr<Renderer> r;
  try {
    r = std::make_unique<Renderer>(w);
  } catch (const std::runtime_error& e) {
    GTEST_SKIP() << "no EGL here: " << e.what();
  }
  const RenderedFrame f = r->render(3);
  ASSERT_EQ(f.color_bgr.type(), CV_8UC3);
  ASSERT_EQ(f.color_bgr.cols, 1280);
  ASSERT_EQ(f.color_bgr.rows, 720);
  ASSERT_EQ(f.depth_sensor_m.type(), CV_32FC1);
  ASSERT_EQ(f.depth_sensor_m.size(), f.color_bgr.size());
  ASSERT_EQ(f.seg.size(), f.color_bgr.size());
  // Depth in metres: the table and bag are 0.35-0.65 m away; most sensor pixels read 0.
  int valid = 0;
  for (int v = 0; v < 720; ++v)
    for (int u = 0; u < 1280; ++u) {
      const float z = f.depth_sensor_m.at<float>(v, u);
      ASSERT_TRUE(std::isfinite(z));
      if (z > 0) {
        ++valid;
        EXPECT_GT(z, 0.25f);
        EXPECT_LT(z, 0.8f);
      }
    }
  const double zero_fraction = 1.0 - valid / (1280.0 * 720.0);
  EXPECT_GT(zero_fraction, 0.7);
  EXPECT_LT(zero_fraction, 0.97);
  // True depth under the image centre: the table plane seen along the optical axis.
  const auto cam = make_camera_model(c.camera, c.table_z_m);
  const auto p_table = cam.pixel_to_world({639.5, 359.5});
  ASSERT_TRUE(p_table);
  const float z_centre = f.depth_true_m.at<float>(359, 639);
  if (f.seg.at<std::uint8_t>(359, 639) == kSegMat || f.seg.at<std::uint8_t>(359, 639) == kSegTable)
    EXPECT_NEAR(z_centre, cam.depth_of(*p_table), 0.002);
  // The ball appears where the pinhole model says (MuJoCo's camera is the planners' camera).
  const auto uv = cam.world_to_pixel(w.ball_position_W());
  ASSERT_TRUE(uv);
  cv::Mat ball_mask = f.seg_scene == kSegBall;
  const cv::Moments mo = cv::moments(ball_mask, true);
  ASSERT_GT(mo.m00, 500) << "the ball is visible";
  EXPECT_NEAR(mo.m10 / mo.m00, uv->x(), 6.0);
  EXPECT_NEAR(mo.m01 / mo.m00, uv->y(), 6.0);
  EXPECT_GT(cv::countNonZero(f.seg == kSegFilm), 20000) << "film drawn";
  // Same seed, same frame.
  const RenderedFrame g = r->render(3);
  EXPECT_EQ(cv::norm(f.color_bgr, g.color_bgr, cv::NORM_INF), 0.0);
  // The colour sensor clips each channel at its own level (FilmLook::white_level_bgr): no pixel
  // passes it, and the film's highlights reach it; with a neutral level blue goes above it.
  const FilmLook look;
  std::vector<cv::Mat> ch;
  cv::split(f.color_bgr, ch);
  for (int c = 0; c < 3; ++c) {
    double lo = 0, hi = 0;
    cv::minMaxLoc(ch[c], &lo, &hi);
    EXPECT_LE(hi, std::round(255 * look.white_level_bgr[c])) << "channel " << c;
    EXPECT_GE(hi, std::round(255 * look.white_level_bgr[c]) - 1)
        << "channel " << c << ": highlights clip";
  }
  FilmLook neutral;
  neutral.white_level_bgr = Eigen::Vector3d::Ones();
  const RenderedFrame n = Renderer(w, neutral).render(3);
  std::vector<cv::Mat> nch;
  cv::split(n.color_bgr, nch);
  double blue_max = 0;
  cv::minMaxLoc(nch[0], nullptr, &blue_max);
  EXPECT_GT(blue_max, std::round(255 * look.white_level_bgr[0]));
}

TEST(SimRenderer, CrinkleFollowsTheFilmsBendFlatFilmStaysAtTheFloor) {
  // A 9 x 5 grid at 2 cm pitch: flat, then folded along the column i = 4 by 60 degrees. Flat film
  // carries only the floor's share of the crinkle everywhere; the folded film the full crinkle on
  // the fold and the floor two columns away, where both sides are planes again.
  FilmLook look;
  look.crinkle_floor = 0.1;
  look.bend_full_rad = 0.35;
  const int nx = 9, ny = 5;
  std::vector<Eigen::Vector3d> flat, folded;
  const double half = 30.0 * M_PI / 180.0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      flat.emplace_back(0.02 * i, 0.02 * j, 0.0);
      const double d = 0.02 * std::abs(i - 4);
      folded.emplace_back(0.02 * 4 + (i < 4 ? -1 : 1) * d * std::cos(half), 0.02 * j,
                          d * std::sin(half));
    }
  const FilmBendField f = film_bend_field(flat, nx, ny, look);
  for (std::size_t k = 0; k < f.amount.size(); ++k) {
    EXPECT_NEAR(f.amount[k], 0.1, 1e-9);
    EXPECT_NEAR(std::abs(f.normal[k].z()), 1.0, 1e-9);
  }
  const FilmBendField g = film_bend_field(folded, nx, ny, look);
  for (int j = 0; j < ny; ++j) {
    EXPECT_NEAR(g.amount[j * nx + 4], 1.0, 1e-9) << "on the fold, row " << j;
    EXPECT_NEAR(g.amount[j * nx + 1], 0.1, 1e-9) << "a plane again, row " << j;
    EXPECT_NEAR(g.amount[j * nx + 7], 0.1, 1e-9);
    // The smooth normal on the fold lies between the two planes' normals (each 30 degrees from
    // vertical; area-weighted over the grid's unequal triangle fan, so not exactly vertical).
    EXPECT_GT(std::abs(g.normal[j * nx + 4].z()), std::cos(15.0 * M_PI / 180.0));
  }
  EXPECT_THROW(film_bend_field(flat, nx + 1, ny, look), InputError);
}

TEST(SimRealism, DataFrameIsTheResizedCentreQuarter) {
  cv::Mat full(720, 1280, CV_8UC3, cv::Scalar(0, 0, 0));
  full(cv::Rect(320, 180, 640, 360)).setTo(cv::Scalar(255, 255, 255));
  const cv::Mat d = to_data_frame(full);
  EXPECT_EQ(d.cols, 64);
  EXPECT_EQ(d.rows, 36);
  EXPECT_EQ(cv::countNonZero(d.reshape(1) == 255), 64 * 36 * 3);
}

TEST(SimRealism, StatisticsOfKnownFrames) {
  cv::Mat white(36, 64, CV_8UC3, cv::Scalar(250, 250, 250)),
      green(36, 64, CV_8UC3, cv::Scalar(60, 120, 20));
  cv::Mat depth = cv::Mat::zeros(36, 64, CV_16UC1);
  depth(cv::Rect(0, 0, 16, 36)).setTo(400);
  const auto a = frame_set_stats({white}, {depth});
  EXPECT_DOUBLE_EQ(a.white_fraction, 1.0);
  EXPECT_DOUBLE_EQ(a.edge_density, 0.0);
  EXPECT_DOUBLE_EQ(a.depth_zero, 0.75);
  const auto b = frame_set_stats({green}, {depth});
  EXPECT_NEAR(hsv_bhattacharyya(a, a), 0.0, 1e-6);
  EXPECT_GT(hsv_bhattacharyya(a, b), 0.9);
  EXPECT_THROW(frame_set_stats({}, {}), InputError);
}

}  // namespace
}  // namespace clearbag::sim

#include "clearbag/vision/classical_planner.hpp"
#include "common/test_util.hpp"

namespace clearbag::sim {
namespace {

TEST(SimRenderer, ClassicalPlannerFindsTheBallAndAContourOnSimFrames) {
  // The paper's classical planner on simulated frames, as on real ones: the orange ball where the
  // camera model projects the simulated ball, and a grasp contour on the film.
  for (const auto& [state, seed] :
       {std::pair{BagState::kFlat, 1}, std::pair{BagState::kCrumpled, 2}}) {
    SimConfig c;
    c.bag = state;
    c.seed = seed;
    World w(c);
    ASSERT_TRUE(w.prepare()) << w.status().reason;
    std::unique_ptr<Renderer> renderer;
    try {
      renderer = std::make_unique<Renderer>(w);
    } catch (const std::runtime_error& e) {
      GTEST_SKIP() << "no EGL here: " << e.what();
    }
    SimCameraConfig cc;
    cc.render_period_s = 0;  // every frame a render of its own
    auto camera = std::make_unique<SimCamera>(SimCamera::Mode::kLive, w, *renderer, cc, 5);
    const auto frame = camera->next_frame();
    ASSERT_TRUE(frame);
    auto planner = vision::make_classical_planner("classical");
    const PlanResult plan = planner->plan(*frame);
    const auto& det = dynamic_cast<const vision::ClassicalPlannerBase&>(*planner).last_detection();
    ASSERT_TRUE(det.ball) << to_string(state) << " seed " << seed << ": " << plan.no_grasp_reason;
    const auto uv = w.camera_model()->world_to_pixel(w.ball_position_W());
    ASSERT_TRUE(uv);
    EXPECT_LT((det.ball->centre_px - *uv).norm(), 15.0) << to_string(state) << " seed " << seed;
    ASSERT_TRUE(plan.found()) << to_string(state) << " seed " << seed << ": "
                              << plan.no_grasp_reason;
    // The chosen contour lies on the bag (ground truth under its centroid).
    const auto p_W = w.camera_model()->pixel_to_world(plan.best().uv_px);
    ASSERT_TRUE(p_W);
    EXPECT_NE(w.classify_point(*p_W), SpotLabel::kOffBag) << to_string(state) << " seed " << seed;
  }
}

}  // namespace
}  // namespace clearbag::sim

namespace clearbag::sim {
namespace {

TEST(SimRenderer, RejectsAnInvalidFilmLookNamingTheField) {
  FilmLook look;
  EXPECT_NO_THROW(look.validate());
  look.noise_sigma = -0.1;
  {
    const std::string msg = clearbag::test::config_error([&] { look.validate(); });
    EXPECT_NE(msg.find("noise_sigma"), std::string::npos) << "no ConfigError naming it: " << msg;
  }
  // The mat and noise fields are checked too, each by name.
  auto expect_named = [](const FilmLook& bad, const std::string& field) {
    const std::string msg = clearbag::test::config_error([&] { bad.validate(); });
    EXPECT_NE(msg.find(field), std::string::npos)
        << "no ConfigError naming " << field << ": " << msg;
  };
  FilmLook red;
  red.mat_red_sd = -0.1;
  expect_named(red, "mat_red_sd");
  FilmLook sheen;
  sheen.mat_sheen = std::nan("");
  expect_named(sheen, "mat_sheen");
  FilmLook rim;
  rim.rim_width_m = 0.2;
  expect_named(rim, "rim_width_m");
  FilmLook chroma;
  chroma.noise_chroma_sigma = 2;
  expect_named(chroma, "noise_chroma_sigma");
  FilmLook pink;
  pink.tint_bgr = Eigen::Vector3d(0.8, std::nan(""), 0.9);
  EXPECT_THROW(pink.validate(), ConfigError);
  World w(SimConfig{});
  EXPECT_THROW(Renderer(w, look), ConfigError) << "checked before any EGL work";
}

}  // namespace
}  // namespace clearbag::sim

namespace clearbag::sim {
namespace {

TEST(SimRealism, RegionStatisticsSplitFramesByColourAndCountEdgesPerRegion) {
  // Left half mat green, right half grey film with a white square: known shares, means and edges.
  cv::Mat f(36, 64, CV_8UC3, cv::Scalar(122, 137, 55));
  f(cv::Rect(32, 0, 32, 36)).setTo(cv::Scalar(180, 180, 185));
  f(cv::Rect(40, 10, 8, 8)).setTo(cv::Scalar(250, 250, 250));
  f(cv::Rect(4, 4, 4, 4)).setTo(cv::Scalar(30, 90, 230));  // orange ball pixels
  const auto r = region_stats({f, f});
  ASSERT_EQ(r.size(), 4u);
  const auto& mat = r[static_cast<int>(ColourRegion::kMat)];
  const auto& film = r[static_cast<int>(ColourRegion::kFilm)];
  const auto& ball = r[static_cast<int>(ColourRegion::kBall)];
  EXPECT_NEAR(mat.share, (32.0 * 36 - 16) / (64 * 36), 1e-9);
  EXPECT_NEAR(film.share, 0.5, 1e-9);
  EXPECT_NEAR(ball.share, 16.0 / (64 * 36), 1e-9);
  EXPECT_DOUBLE_EQ(r[static_cast<int>(ColourRegion::kZip)].share, 0.0);
  EXPECT_NEAR(mat.mean_bgr[1], 137, 1e-9);
  EXPECT_NEAR(film.white_fraction, 64.0 / (32 * 36), 1e-9);
  EXPECT_DOUBLE_EQ(film.min_p50, 180);
  EXPECT_DOUBLE_EQ(film.min_p90, 180);
  EXPECT_DOUBLE_EQ(mat.white_fraction, 0.0);
  // Edges: the white square's outline is on the film; the mat/film boundary and the ball have some.
  EXPECT_GT(film.edge_density, 0.0);
  EXPECT_NEAR(mat.edge_share + film.edge_share + ball.edge_share + r[3].edge_share, 1.0, 1e-9);
  EXPECT_NEAR(cv::sum(film.hsv_hist)[0], 1.0, 1e-5);
  EXPECT_THROW(region_stats({}), InputError);
  EXPECT_THROW(region_stats({cv::Mat(36, 64, CV_8UC1, cv::Scalar(0))}), InputError);
}

TEST(SimRenderer, LookOverridesSetFieldsAndNameBadInput) {
  const FilmLook l =
      with_look_overrides(FilmLook{}, "haze=0.3,tint_bgr=0.7/0.71/0.74,long_creases=10");
  EXPECT_DOUBLE_EQ(l.haze, 0.3);
  EXPECT_DOUBLE_EQ(l.tint_bgr[1], 0.71);
  EXPECT_EQ(l.long_creases, 10);
  EXPECT_DOUBLE_EQ(with_look_overrides(FilmLook{}, "").haze, FilmLook{}.haze);
  auto expect_named = [](const std::string& spec, const std::string& word) {
    const std::string msg =
        clearbag::test::input_error([&] { with_look_overrides(FilmLook{}, spec); });
    EXPECT_NE(msg.find(word), std::string::npos) << "spec " << spec << ": '" << msg << "'";
  };
  expect_named("hazee=0.3", "hazee");
  expect_named("haze=abc", "haze");
  expect_named("haze", "name=value");
  expect_named("tint_bgr=0.7/0.7", "tint_bgr");
  expect_named("long_creases=2.5", "long_creases");
  expect_named("haze=1.5", "haze");  // out of range: validate()'s ConfigError
  expect_named("crinkle_scale=0.1", "crinkle_scale");
  expect_named("ball_bgr=0.1/1.2/0.5", "ball_bgr");
  EXPECT_DOUBLE_EQ(with_look_overrides(FilmLook{}, "ball_bgr=0.15/0.3/1").ball_bgr[1], 0.3);
}

}  // namespace
}  // namespace clearbag::sim
