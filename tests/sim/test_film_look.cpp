// Tests of the film look: its file and JSON forms, that a renderer draws its world's configured
// look, and that its texture parameters move the statistics of `clearbag lab realism` the way
// docs/design/film_texture.md says, on rendered frames.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>

#include "clearbag/core/errors.hpp"
#include "clearbag/sim/realism.hpp"
#include "clearbag/sim/renderer.hpp"
#include "clearbag/sim/sim_config_json.hpp"
#include "clearbag/sim/sim_state.hpp"
#include "clearbag/sim/texture_stats.hpp"
#include "common/test_util.hpp"

namespace clearbag::sim {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(FilmLookFile, SetsTheNamedFieldsOverTheGivenLook) {
  const std::string path = write_temp("look_ok.txt",
                                      "# a look\n"
                                      "haze = 0.3\n"
                                      "\n"
                                      "tint_bgr = 0.7/0.71/0.74   # pinker\n"
                                      "long_creases=10\n");
  FilmLook base;
  base.specular = 0.2;
  const FilmLook l = film_look_from_file(base, path);
  EXPECT_DOUBLE_EQ(l.haze, 0.3);
  EXPECT_DOUBLE_EQ(l.tint_bgr[1], 0.71);
  EXPECT_EQ(l.long_creases, 10);
  EXPECT_DOUBLE_EQ(l.specular, 0.2) << "fields the file does not name keep the given look's";
  std::remove(path.c_str());
}

TEST(FilmLookFile, NamesTheFileLineAndFieldOfBadInput) {
  auto message = [](const std::string& text) {
    const std::string path = write_temp("look_bad.txt", text);
    const std::string msg =
        clearbag::test::input_error([&] { film_look_from_file(FilmLook{}, path); });
    std::remove(path.c_str());
    return msg;
  };
  const std::string unknown = message("haze = 0.3\n\nhazee = 0.3\n");
  EXPECT_NE(unknown.find("hazee"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("line 3"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("look_bad.txt"), std::string::npos) << unknown;
  const std::string malformed = message("zip_edge_m = 4mm\n");
  EXPECT_NE(malformed.find("zip_edge_m"), std::string::npos) << malformed;
  EXPECT_NE(message("haze 0.3\n").find("line 1"), std::string::npos);
  EXPECT_NE(message("haze = 0.3, specular = 0.1\n").find("one 'name = value'"), std::string::npos);
  // Out of range: validate()'s ConfigError names the field.
  const std::string path = write_temp("look_range.txt", "zip_edge_m = 0.2\n");
  const std::string range =
      clearbag::test::config_error([&] { film_look_from_file(FilmLook{}, path); });
  EXPECT_NE(range.find("zip_edge_m"), std::string::npos) << range;
  std::remove(path.c_str());
  const std::string missing = clearbag::test::input_error(
      [&] { film_look_from_file(FilmLook{}, testing::TempDir() + "no_such_look.txt"); });
  EXPECT_NE(missing.find("no_such_look.txt"), std::string::npos) << missing;
}

TEST(FilmLookFile, TheRepositorysLookFilesAreValidAndGiveTheLooksTheyAreNamedFor) {
  const std::string dir = std::string(CLEARBAG_SOURCE_DIR) + "/results/realism/";
  const auto load = [&](const std::string& name) {
    return film_look_from_file(FilmLook{}, dir + name);
  };
  // The measured alternatives, each stated in full over the defaults.
  const FilmLook mjcf = load("look_mjcf_light.txt");
  EXPECT_EQ(mjcf.fold_line_dark, 0.0);
  EXPECT_EQ(mjcf.key_light_shadow, 0.0);
  EXPECT_EQ(mjcf.key_light_pos_m, Eigen::Vector3d(0.8, -0.2, 1.6)) << "the MJCF's light";
  const FilmLook before = load("look_before.txt");
  EXPECT_DOUBLE_EQ(before.zip_edge_m, 0.0);
  EXPECT_NE(before.bend_full_rad, FilmLook{}.bend_full_rad);
  EXPECT_EQ(before.key_light_pos_m, mjcf.key_light_pos_m);
  const FilmLook strong = load("look_strong_creases.txt");
  EXPECT_GT(strong.crease_amplitude, mjcf.crease_amplitude);
  EXPECT_EQ(strong.fold_line_dark, 0.0);
  const FilmLook lines = load("look_fold_lines.txt");
  EXPECT_GT(lines.fold_line_dark, 0.0);
  EXPECT_EQ(lines.key_light_pos_m, mjcf.key_light_pos_m) << "fold lines alone";
  const FilmLook lit = load("look_lit_ball.txt");
  EXPECT_GT(lit.key_light_shadow, 0.0);
  EXPECT_GT(lit.key_light_pos_m.y(), 0.5) << "the key light on the table's far side";
  EXPECT_EQ(lit.fold_line_dark, 0.0) << "the lit ball alone";
  // The measured camera noise is the default's; the alternatives were measured with less.
  EXPECT_EQ(json_detail::write(load("look_camera_noise.txt")), json_detail::write(FilmLook{}));
  EXPECT_LT(mjcf.noise_sigma, FilmLook{}.noise_sigma);
  EXPECT_EQ(lines.noise_sigma, mjcf.noise_sigma);
  EXPECT_EQ(lit.noise_sigma, mjcf.noise_sigma);
  // The default look is the fold lines with the lit ball: its file changes nothing.
  const FilmLook both = load("look_fold_lines_lit_ball.txt");
  EXPECT_EQ(json_detail::write(both), json_detail::write(FilmLook{}));
  EXPECT_EQ(both.fold_line_dark, lines.fold_line_dark);
  EXPECT_EQ(both.key_light_pos_m, lit.key_light_pos_m);
}

// One flat bag (seed 1), rendered with two looks at the same noise seed, at the data set's size.
class FilmLookOnAFrame : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SimConfig c;
    c.bag = BagState::kFlat;
    c.seed = 1;
    world_ = std::make_unique<World>(c);
    if (!world_->prepare()) world_.reset();
  }
  static void TearDownTestSuite() { world_.reset(); }
  // The 64x36 data frame and the film's pixels there (film in front of all at the full size).
  bool render(const FilmLook& look, cv::Mat& data, cv::Mat& film_mask) {
    if (!world_) return false;
    std::unique_ptr<Renderer> r;
    try {
      r = std::make_unique<Renderer>(*world_, look);
    } catch (const std::runtime_error&) {
      return false;
    }
    const RenderedFrame f = r->render(7);
    data = to_pipeline_frame(f.color_bgr, {64, 36});
    const cv::Mat film_full = f.seg == kSegFilm;
    film_mask = to_pipeline_frame(film_full, {64, 36}) == 255;
    return true;
  }
  // Full-size frames of the same state and noise seed with looks a and b (nullopt: no EGL or
  // world), and their grey levels' absolute difference.
  struct FramePair {
    RenderedFrame a, b;
    cv::Mat grey_a, grey_b, diff;
  };
  std::optional<FramePair> render_pair(const FilmLook& look_a, const FilmLook& look_b) {
    if (!world_) return std::nullopt;
    std::unique_ptr<Renderer> ra, rb;
    try {
      ra = std::make_unique<Renderer>(*world_, look_a);
      rb = std::make_unique<Renderer>(*world_, look_b);
    } catch (const std::runtime_error&) {
      return std::nullopt;
    }
    FramePair p{ra->render(7), rb->render(7), {}, {}, {}};
    cv::cvtColor(p.a.color_bgr, p.grey_a, cv::COLOR_BGR2GRAY);
    cv::cvtColor(p.b.color_bgr, p.grey_b, cv::COLOR_BGR2GRAY);
    cv::absdiff(p.grey_a, p.grey_b, p.diff);
    return p;
  }
  static std::unique_ptr<World> world_;
};
std::unique_ptr<World> FilmLookOnAFrame::world_;

TEST_F(FilmLookOnAFrame, SameLookAndSeedGiveTheSameFrame) {
  cv::Mat a, b, m;
  if (!render(FilmLook{}, a, m) || !render(FilmLook{}, b, m)) GTEST_SKIP() << "no EGL or world";
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

TEST_F(FilmLookOnAFrame, LessCrinkleOnFlatFilmLowersTheFilmsHighBandShare) {
  FilmLook more, less;
  more.crinkle_floor = 0.4;
  less.crinkle_floor = 0.0;
  cv::Mat a, b, film;
  if (!render(more, a, film) || !render(less, b, film)) GTEST_SKIP() << "no EGL or world";
  ASSERT_GT(cv::countNonZero(film), 100) << "film seen at 64x36";
  const double hb_more = texture_sums(grey_levels(a), film).high_band_share();
  const double hb_less = texture_sums(grey_levels(b), film).high_band_share();
  EXPECT_LT(hb_less, hb_more - 0.02) << "crinkle floor 0.4: " << hb_more << ", 0: " << hb_less;
}

TEST_F(FilmLookOnAFrame, ASoftZipEdgeLowersTheStripsLaplacian) {
  FilmLook sharp, soft;
  sharp.zip_edge_m = 0.0;
  soft.zip_edge_m = 0.006;
  cv::Mat a, b, film;
  if (!render(sharp, a, film) || !render(soft, b, film)) GTEST_SKIP() << "no EGL or world";
  // The strip's pixels by the realism report's colour rule, on the sharp frame, for both.
  cv::Mat hsv, zip(a.size(), CV_8U, cv::Scalar(0));
  cv::cvtColor(a, hsv, cv::COLOR_BGR2HSV);
  for (int v = 0; v < hsv.rows; ++v)
    for (int u = 0; u < hsv.cols; ++u)
      if (colour_region(hsv.at<cv::Vec3b>(v, u)) == ColourRegion::kZip) zip.at<uchar>(v, u) = 255;
  ASSERT_GT(cv::countNonZero(zip), 5) << "zip strip seen at 64x36";
  const double lap_sharp = texture_sums(grey_levels(a), zip).mean_abs_laplacian();
  const double lap_soft = texture_sums(grey_levels(b), zip).mean_abs_laplacian();
  EXPECT_LT(lap_soft, lap_sharp) << "sharp " << lap_sharp << ", soft " << lap_soft;
}

// The physics does not read the renderer: the arm driven through the settled bag for 0.25 s of
// sim time ends in the same state bit for bit whether nothing renders it, the default look renders
// it every 25 ms, or the base look (results/realism/look_mjcf_light.txt: another key light, no
// fold lines, no shadow) does.
TEST_F(FilmLookOnAFrame, RenderingWithAnyLookLeavesThePhysicsBitForBitAsItIs) {
  if (!world_) GTEST_SKIP() << "the settled world is not available";
  const SimState start = world_->save_state();
  JointVector qdot_rad_s;
  qdot_rad_s << 0.2, -0.15, 0.1, 0.2, -0.1, 0.15, 0.3;
  const int steps = static_cast<int>(std::lround(0.025 / world_->timestep_s()));
  auto run = [&](const FilmLook* look) -> std::optional<std::string> {
    world_->restore_state(start);
    std::unique_ptr<Renderer> r;
    if (look) {
      try {
        r = std::make_unique<Renderer>(*world_, *look);
      } catch (const std::runtime_error&) {
        return std::nullopt;  // no EGL here
      }
    }
    world_->command_joint_velocity(qdot_rad_s);
    world_->command_gripper({0.01, 10.0});
    for (int k = 0; k < 10; ++k) {
      if (r) r->render(100 + k);
      if (!world_->step(steps)) return std::nullopt;
    }
    return world_->save_state().to_bytes();
  };
  const std::string dir = std::string(CLEARBAG_SOURCE_DIR) + "/results/realism/";
  const FilmLook base = film_look_from_file(FilmLook{}, dir + "look_mjcf_light.txt");
  const FilmLook defaults;
  const auto blind = run(nullptr), blind_again = run(nullptr), seen = run(&defaults),
             seen_base = run(&base);
  world_->restore_state(start);  // the fixture's other tests render the settled bag
  ASSERT_TRUE(blind && blind_again) << "the drive made the world unstable";
  ASSERT_EQ(*blind, *blind_again) << "a restored state replays exactly";
  EXPECT_NE(*blind, start.to_bytes()) << "the arm moved";
  if (!seen || !seen_base) GTEST_SKIP() << "no EGL: nothing rendered";
  EXPECT_TRUE(*seen == *blind) << "rendering the default look changed the physics";
  EXPECT_TRUE(*seen_base == *blind) << "rendering the base look changed the physics";
}

TEST_F(FilmLookOnAFrame, ARendererDrawsItsWorldsConfiguredLook) {
  if (!world_) GTEST_SKIP() << "no world";
  SimConfig c = world_->config();
  c.look.crinkle_floor = 0.4;
  World configured(c);  // the same bag state (same seed), another look
  ASSERT_TRUE(configured.prepare());
  const auto frame = [](const World& w, const FilmLook* look) -> std::optional<cv::Mat> {
    try {
      auto r = look ? std::make_unique<Renderer>(w, *look) : std::make_unique<Renderer>(w);
      return r->render(7).color_bgr;
    } catch (const std::runtime_error&) {
      return std::nullopt;
    }
  };
  const auto own = frame(configured, nullptr), given = frame(*world_, &c.look),
             plain = frame(*world_, nullptr);
  if (!own || !given || !plain) GTEST_SKIP() << "no EGL";
  EXPECT_EQ(cv::norm(*own, *given, cv::NORM_INF), 0.0)
      << "Renderer(world) draws world.config().look";
  EXPECT_GT(cv::norm(*own, *plain, cv::NORM_L1), 0.0) << "the default look is another frame";
}

TEST_F(FilmLookOnAFrame, FoldLinesDarkenTheFilmInLinesAndNothingOffIt) {
  FilmLook none = world_ ? world_->config().look : FilmLook{};
  none.fold_line_dark = 0;
  none.fold_line_width_m = 0.003;  // narrow lines, a few pixels wide at full size
  FilmLook lines = none;
  lines.fold_line_dark = 0.5;
  const auto pair = render_pair(none, lines);
  if (!pair) GTEST_SKIP() << "no EGL or world";
  const auto& [a, b, grey_a, grey_b, diff] = *pair;
  // The lens blur spreads a line by a few pixels: off the film (dilated by 5 px) nothing changes.
  cv::Mat near_film;
  cv::dilate(a.seg == kSegFilm, near_film, cv::Mat(), {-1, -1}, 5);
  EXPECT_EQ(cv::countNonZero(diff > 2 & ~near_film), 0);
  const cv::Mat film = a.seg == kSegFilm;
  EXPECT_LT(cv::mean(grey_b, film)[0], cv::mean(grey_a, film)[0] - 1.0) << "the film is darker";
  // Lines, not a veil: most film pixels keep their brightness.
  EXPECT_LT(cv::countNonZero((diff > 8) & film), cv::countNonZero(film) / 2);
}

TEST_F(FilmLookOnAFrame, TautFilmOverTheBallLosesItsCrinkleAndNothingFarFromTheBallChanges) {
  FilmLook crinkled, taut, smooth;
  crinkled.crinkle_floor = 1;  // full crinkle on the flat bag to take away
  crinkled.ball_taut_m = 0;
  crinkled.fold_line_dark = 0;
  taut = smooth = crinkled;
  taut.ball_taut_m = 0.03;
  smooth.crinkle_gain_m = 0;  // film without crinkle: neither its normals nor its haze vary
  smooth.haze_crinkle = 0;
  const auto pair = render_pair(crinkled, taut), crinkle = render_pair(crinkled, smooth),
             left = render_pair(taut, smooth);
  if (!pair || !crinkle || !left) GTEST_SKIP() << "no EGL or world";
  const auto& [a, b, grey_a, grey_b, diff] = *pair;
  const cv::Mat over_ball = (a.seg_scene == kSegBall) & (a.seg == kSegFilm);
  ASSERT_GT(cv::countNonZero(over_ball), 500) << "film over the ball at full size";
  // Film within 3 cm of a 2 cm ball projects within about 70 px of its rim (20 px per cm here),
  // the lens blur adds a few: beyond 150 px the frames are the same.
  cv::Mat near_ball;
  cv::dilate(a.seg_scene == kSegBall, near_ball, cv::Mat(), {-1, -1}, 150);
  EXPECT_EQ(cv::countNonZero(diff & ~near_ball), 0);
  // Over the ball, the taut frame is nearer the one without crinkle than the crinkled frame is
  // (the film's distance from the ball sets how near; the camera noise is the same in all three).
  const double crinkle_there = cv::mean(crinkle->diff, over_ball)[0];
  const double left_there = cv::mean(left->diff, over_ball)[0];
  EXPECT_GT(crinkle_there, 1.0) << "the crinkle shows over the ball";
  EXPECT_LT(left_there, 0.6 * crinkle_there)
      << "crinkled " << crinkle_there << ", taut " << left_there;
}

TEST_F(FilmLookOnAFrame, TheKeyLightFromTheFarSideLightsTheBallsTopAndItsShadowFallsOnTheFilm) {
  // The MJCF's key light is the model's one shadow-casting light, the light the renderer moves.
  if (!world_) GTEST_SKIP() << "no world";
  FilmLook mjcf;
  mjcf.key_light_pos_m = {0.8, -0.2, 1.6};
  mjcf.key_light_dir = {-0.2, 0.2, -1.0};
  mjcf.key_light_shadow = 0;
  const mjModel* m = world_->model();
  int key = -1;
  for (int k = 0; k < m->nlight; ++k)
    if (m->light_castshadow[k]) key = key < 0 ? k : -2;
  ASSERT_GE(key, 0) << "one shadow-casting light in the model";
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(m->light_pos[3 * key + c], mjcf.key_light_pos_m[c], 1e-9);
    EXPECT_NEAR(m->light_dir[3 * key + c], mjcf.key_light_dir.normalized()[c], 1e-6);
  }
  // From the far side (+y, the image's top) and above, aimed at the bag, with the ball's shadow.
  FilmLook far = mjcf;
  far.key_light_pos_m = {0.55, 0.8, 1.6};
  far.key_light_dir = Eigen::Vector3d(0.55, 0.086, -0.028) - far.key_light_pos_m;
  FilmLook shadowed = far;
  shadowed.key_light_shadow = 0.6;
  const auto lit = render_pair(mjcf, far), shade = render_pair(far, shadowed);
  if (!lit || !shade) GTEST_SKIP() << "no EGL";
  // The ball's grey levels in its upper half less those in its lower half, as the camera sees it.
  const auto top_less_bottom = [](const RenderedFrame& f, const cv::Mat& grey) {
    const cv::Mat ball = f.seg_scene == kSegBall;
    const cv::Rect box = cv::boundingRect(ball);
    cv::Mat upper = cv::Mat::zeros(ball.size(), CV_8U), lower = upper.clone();
    upper(cv::Rect(box.x, box.y, box.width, box.height / 2)).setTo(255);
    lower(cv::Rect(box.x, box.y + box.height / 2, box.width, box.height - box.height / 2))
        .setTo(255);
    return cv::mean(grey, ball & upper)[0] - cv::mean(grey, ball & lower)[0];
  };
  EXPECT_GT(top_less_bottom(lit->b, lit->grey_b), top_less_bottom(lit->a, lit->grey_a) + 3.0);
  // The shadow only darkens, and only the film.
  cv::Mat darker;
  cv::subtract(shade->grey_a, shade->grey_b, darker);
  cv::Mat brighter;
  cv::subtract(shade->grey_b, shade->grey_a, brighter);
  cv::Mat near_film;
  cv::dilate(shade->a.seg == kSegFilm, near_film, cv::Mat(), {-1, -1}, 5);  // the lens blur
  EXPECT_EQ(cv::countNonZero((shade->diff > 1) & ~near_film), 0);
  EXPECT_EQ(cv::countNonZero(brighter > 1), 0);
  EXPECT_GT(cv::countNonZero(darker > 10), 200) << "a shadow on the film";
}

TEST(FilmGridTriangles, SplitEachSquareAlongOneDiagonalSquareBySquareInRowOrder) {
  // 3 x 2 nodes:  3 4 5
  //               0 1 2
  const std::vector<std::array<int, 3>> expected = {{0, 1, 4}, {0, 4, 3}, {1, 2, 5}, {1, 5, 4}};
  EXPECT_EQ(film_grid_triangles(3, 2), expected);
  EXPECT_TRUE(film_grid_triangles(1, 5).empty());
  EXPECT_TRUE(film_grid_triangles(4, 1).empty());
  // Any grid: 2 (nx - 1) (ny - 1) triangles, each of half a unit square on the plane grid x = i,
  // y = j, wound counter-clockwise (+z); their areas sum to the grid's.
  for (const auto& [nx, ny] : {std::pair{2, 2}, std::pair{5, 4}, std::pair{12, 13}}) {
    const auto tri = film_grid_triangles(nx, ny);
    ASSERT_EQ(tri.size(), 2u * (nx - 1) * (ny - 1));
    double area = 0;
    for (const auto& t : tri) {
      Eigen::Vector3d p[3];
      for (int k = 0; k < 3; ++k) p[k] = {double(t[k] % nx), double(t[k] / nx), 0.0};
      const double a = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).z();
      EXPECT_DOUBLE_EQ(a, 0.5);
      area += a;
    }
    EXPECT_DOUBLE_EQ(area, double(nx - 1) * (ny - 1));
  }
}

// The triangles of an nx x ny grid whose row-major nodes start at `first`.
std::vector<std::array<int, 3>> grid_triangles(int nx, int ny, int first = 0) {
  std::vector<std::array<int, 3>> t = film_grid_triangles(nx, ny);
  for (auto& tri : t)
    for (int& k : tri) k += first;
  return t;
}

// A 5 x 4 grid in the plane z = 0, folded about the column i = 2 by `angle` (the part i > 2 turns
// up about the line x = 2): against an independent count of which edges lie on the fold.
TEST(FilmFoldEdges, OnlyTheEdgesOnAFoldCarryALineAndItGrowsWithTheFoldsAngle) {
  const int nx = 5, ny = 4;
  auto grid = [&](double angle) {
    std::vector<Eigen::Vector3d> p;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        p.emplace_back(i <= 2 ? i : 2 + (i - 2) * std::cos(angle), j,
                       i <= 2 ? 0.0 : (i - 2) * std::sin(angle));
    return p;
  };
  FilmLook look;
  look.fold_line_full_rad = 0.8;
  const auto flat = film_fold_edges(grid(0.0), grid_triangles(nx, ny), look);
  // Edges two triangles share: (nx - 2) * (ny - 1) vertical, (nx - 1) * (ny - 2) horizontal and
  // (nx - 1) * (ny - 1) diagonals; the border's are one triangle's.
  EXPECT_EQ(flat.size(), static_cast<std::size_t>((nx - 2) * (ny - 1) + (nx - 1) * (ny - 2) +
                                                  (nx - 1) * (ny - 1)));
  for (const auto& [edge, strength] : flat) EXPECT_NEAR(strength, 0.0, 1e-12);
  for (double angle : {0.4, 1.2}) {
    const auto folded = film_fold_edges(grid(angle), grid_triangles(nx, ny), look);
    const double x = std::min(1.0, angle / 0.8), expected = x * x * (3 - 2 * x);
    for (const auto& [edge, strength] : folded) {
      const bool on_fold = edge.first % nx == 2 && edge.second % nx == 2;  // both on i = 2
      EXPECT_NEAR(strength, on_fold ? expected : 0.0, 1e-9)
          << "edge " << edge.first << "-" << edge.second << " at " << angle << " rad";
    }
  }
  EXPECT_THROW(film_fold_edges(grid(0.0), grid_triangles(nx, ny + 1), look), InputError);
}

// Two 2 x 2 layers sharing the edge 0-1 (a seal), the top one tilted up by 0.3 rad about it: the
// shared edge carries the angle between the layers, as the seal of the rendered bag does.
TEST(FilmFoldEdges, AnEdgeTheLayersShareCarriesTheAngleAtWhichTheyMeet) {
  const double a = 0.3;
  const std::vector<Eigen::Vector3d> p = {{0, 0, 0},
                                          {1, 0, 0},
                                          {1, 1, 0},
                                          {0, 1, 0},
                                          {1, std::cos(a), std::sin(a)},
                                          {0, std::cos(a), std::sin(a)}};
  const std::vector<std::array<int, 3>> triangles = {{0, 1, 2}, {0, 2, 3}, {0, 1, 4}, {0, 4, 5}};
  FilmLook look;
  look.fold_line_full_rad = 1.0;
  const auto edges = film_fold_edges(p, triangles, look);
  ASSERT_EQ(edges.count({0, 1}), 1u);
  EXPECT_NEAR(edges.at({0, 1}), a * a * (3 - 2 * a), 1e-9);
}

TEST(FilmLookConfig, EveryFieldReadsBackFromTheJsonAndTheTextForms) {
  FilmLook changed;
  changed.haze = 0.31;
  changed.tint_bgr = {0.5, 0.6, 0.7};
  changed.long_creases = 12;
  changed.fold_shade = 0.2;
  SimConfig c;
  c.look = changed;
  SimConfig back;
  read_sim_config(to_json(c), "sim", back);
  EXPECT_EQ(to_json(back)["look"], to_json(c)["look"]);
  EXPECT_EQ(to_json(back)["look"].size(), to_json(SimConfig{})["look"].size());
  // Each field's text form (the look file's) sets exactly that field.
  const nlohmann::json look = to_json(c)["look"];
  int fields = 0;
  for (const auto& [name, value] : look.items()) {
    const std::string text = value.is_array()
                                 ? value[0].dump() + "/" + value[1].dump() + "/" + value[2].dump()
                                 : value.dump();
    SimConfig one;
    one.look = with_look_overrides(FilmLook{}, name + "=" + text);
    EXPECT_EQ(to_json(one)["look"][name], value) << name << " = " << text;
    ++fields;
  }
  EXPECT_GT(fields, 30) << "the look's JSON has its fields";
}

TEST(FilmLookConfig, ALookOutOfRangeIsRefusedNamingTheField) {
  SimConfig c;
  c.look.fold_shade = 1.5;
  const std::string msg = clearbag::test::config_error([&] { c.validate(); });
  EXPECT_NE(msg.find("fold_shade"), std::string::npos) << msg;
  nlohmann::json j = to_json(SimConfig{});
  j["look"]["hazee"] = 0.3;
  SimConfig d;
  const std::string unknown = clearbag::test::config_error([&] { read_sim_config(j, "sim", d); });
  EXPECT_NE(unknown.find("sim.look.hazee"), std::string::npos) << unknown;
}

}  // namespace
}  // namespace clearbag::sim
