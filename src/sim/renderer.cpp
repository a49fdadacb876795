#include "clearbag/sim/renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <stdexcept>

#include "clearbag/core/errors.hpp"
#include "clearbag/sim/camera_setup.hpp"
#include "clearbag/sim/egl_context.hpp"

namespace clearbag::sim {

namespace {

// Smooth value noise in the bag's own coordinates (for crinkle that moves with the film).
double hash2(int x, int y, std::uint64_t s) {
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull ^
                    static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full ^
                    s * 0x165667B19E3779F9ull;
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 32;
  return (h & 0xFFFFFF) / double(0xFFFFFF);
}
double value_noise(double u, double v, std::uint64_t s) {
  const int x = static_cast<int>(std::floor(u)), y = static_cast<int>(std::floor(v));
  const double fx = u - x, fy = v - y;
  const double sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
  const double a = hash2(x, y, s), b = hash2(x + 1, y, s), c = hash2(x, y + 1, s),
               d = hash2(x + 1, y + 1, s);
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}
// Ridged multi-octave crinkle [-1, 1] at wavelengths 20/10/5/2.5 mm times `scale` (u, v in metres).
double crinkle(double u, double v, std::uint64_t s, double scale) {
  double sum = 0, amp = 1, norm = 0;
  double f = 1.0 / (0.04 * scale);
  for (int o = 0; o < 4; ++o) {
    sum += amp * (1.0 - 2.0 * std::abs(value_noise(u * f, v * f, s + o) - 0.5) * 2.0);
    norm += amp;
    amp *= 0.6;
    f *= 2;
  }
  return sum / norm;
}

// The crinkle of one film layer, precomputed on a grid in the bag's rest coordinates: the ridged
// noise c and its gradient (central differences) [1/m], sampled bilinearly per pixel.
struct CrinkleMap {
  double x0 = 0, y0 = 0, step = 1;
  int nx = 0, ny = 0;
  std::vector<float> c, gx, gy;
  void build(double half_x, double half_y, double step_m, std::uint64_t seed, double scale) {
    step = step_m;
    x0 = -half_x;
    y0 = -half_y;
    nx = static_cast<int>(std::ceil(2 * half_x / step)) + 1;
    ny = static_cast<int>(std::ceil(2 * half_y / step)) + 1;
    c.assign(static_cast<std::size_t>(nx) * ny, 0.f);
    gx = gy = c;
    cv::parallel_for_(cv::Range(0, ny), [&](const cv::Range& r) {
      for (int j = r.start; j < r.end; ++j)
        for (int i = 0; i < nx; ++i)
          c[j * nx + i] = static_cast<float>(crinkle(x0 + i * step, y0 + j * step, seed, scale));
    });
  }
  // Sharp straight creases (the long folds of a used bag): a tent profile of half-width w along
  // random segments, added to c.
  void add_creases(int count, double len_min_m, double len_max_m, double half_width_m,
                   double amplitude, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> U(0.0, 1.0);
    for (int n = 0; n < count; ++n) {
      const Eigen::Vector2d a(x0 + U(rng) * (nx - 1) * step, y0 + U(rng) * (ny - 1) * step);
      const double ang = M_PI * U(rng), len = len_min_m + (len_max_m - len_min_m) * U(rng);
      const Eigen::Vector2d d(std::cos(ang), std::sin(ang));
      const Eigen::Vector2d b = a + len * d;
      const double amp = amplitude * (0.5 + 0.5 * U(rng)) * (U(rng) < 0.5 ? -1.0 : 1.0);
      const int i0 =
          std::max(0, static_cast<int>((std::min(a.x(), b.x()) - half_width_m - x0) / step));
      const int i1 = std::min(
          nx - 1, static_cast<int>((std::max(a.x(), b.x()) + half_width_m - x0) / step) + 1);
      const int j0 =
          std::max(0, static_cast<int>((std::min(a.y(), b.y()) - half_width_m - y0) / step));
      const int j1 = std::min(
          ny - 1, static_cast<int>((std::max(a.y(), b.y()) + half_width_m - y0) / step) + 1);
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
          const Eigen::Vector2d p(x0 + i * step, y0 + j * step);
          const double t = std::clamp((p - a).dot(d), 0.0, len);
          const double dist = (a + t * d - p).norm();
          if (dist < half_width_m)
            c[j * nx + i] += static_cast<float>(amp * (1 - dist / half_width_m));
        }
    }
  }
  void finish() {
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int im = std::max(i - 1, 0), ip = std::min(i + 1, nx - 1);
        const int jm = std::max(j - 1, 0), jp = std::min(j + 1, ny - 1);
        gx[j * nx + i] = static_cast<float>((c[j * nx + ip] - c[j * nx + im]) / ((ip - im) * step));
        gy[j * nx + i] = static_cast<float>((c[jp * nx + i] - c[jm * nx + i]) / ((jp - jm) * step));
      }
  }
  void sample(double x, double y, float& c_out, float& gx_out, float& gy_out) const {
    const double fx = std::clamp((x - x0) / step, 0.0, nx - 1.001),
                 fy = std::clamp((y - y0) / step, 0.0, ny - 1.001);
    const int i = static_cast<int>(fx), j = static_cast<int>(fy);
    const float ax = static_cast<float>(fx - i), ay = static_cast<float>(fy - j);
    const std::size_t k = static_cast<std::size_t>(j) * nx + i;
    auto bil = [&](const std::vector<float>& m) {
      const float top = m[k] + ax * (m[k + 1] - m[k]);
      const float bot = m[k + nx] + ax * (m[k + nx + 1] - m[k + nx]);
      return top + ay * (bot - top);
    };
    c_out = bil(c);
    gx_out = bil(gx);
    gy_out = bil(gy);
  }
};

// Both film layers' bend fields (film_bend_field), bottom then top.
struct FilmBend {
  std::vector<Eigen::Vector3d> normal[2];
  std::vector<double> amount[2];
  std::map<std::pair<int, int>, double> fold_edges;  // both layers' (film_fold_edges), if on
};
// The film particles of a grid triangle (film_grid_triangles' node indices) of one layer.
std::array<int, 3> layer_particles(const BagLayout& bag, const std::array<int, 3>& g,
                                   FilmLayer layer) {
  std::array<int, 3> t;
  for (int k = 0; k < 3; ++k) t[k] = bag.index(g[k] % bag.nodes_x, g[k] / bag.nodes_x, layer);
  return t;
}

FilmBend film_bend_of(const World& world, const FilmLook& look) {
  const auto& bag = world.bag_layout();
  const std::vector<Eigen::Vector3d> P = world.film_positions_W();
  FilmBend b;
  for (int l = 0; l < 2; ++l) {
    const FilmLayer layer = l ? FilmLayer::kTop : FilmLayer::kBottom;
    std::vector<Eigen::Vector3d> grid;
    grid.reserve(static_cast<std::size_t>(bag.nodes_x) * bag.nodes_y);
    for (int j = 0; j < bag.nodes_y; ++j)
      for (int i = 0; i < bag.nodes_x; ++i) grid.push_back(P[bag.index(i, j, layer)]);
    FilmBendField f = film_bend_field(grid, bag.nodes_x, bag.nodes_y, look);
    b.normal[l] = std::move(f.normal);
    b.amount[l] = std::move(f.amount);
  }
  if (look.fold_line_dark > 0) {
    // Both layers' triangles as the renderer draws them, by particle index (the seal ring's
    // particles are both layers').
    std::vector<std::array<int, 3>> triangles;
    for (FilmLayer layer : {FilmLayer::kBottom, FilmLayer::kTop})
      for (const auto& g : film_grid_triangles(bag.nodes_x, bag.nodes_y))
        triangles.push_back(layer_particles(bag, g, layer));
    b.fold_edges = film_fold_edges(P, triangles, look);
  }
  return b;
}

}  // namespace

struct Renderer::Impl {
  const World& world;
  EglContext egl{"clearbag sim renderer"};  // before the MuJoCo contexts, released after them
  mjvScene scn;
  mjrContext con;
  mjvOption opt;
  mjvCamera cam;
  int W, H;
  PinholeCameraModel camera;
  FilmLook look;
  CrinkleMap crinkle[2];  // bottom, top layer
  bool crinkle_ready = false;
  // The film's crinkle depends only on the world's seed: computed at the first frame.
  void ensure_crinkle() {
    if (crinkle_ready) return;
    const auto& bp = world.config().bag_params;
    const std::uint64_t seed = world.config().seed * 31 + 7;
    for (int l = 0; l < 2; ++l) {
      crinkle[l].build(0.5 * bp.size_x_m + 0.005, 0.5 * bp.size_y_m + 0.005, 0.0005,
                       seed + (l == 1 ? 100 : 0), look.crinkle_scale);
      std::mt19937_64 rng(seed * 7 + l);
      crinkle[l].add_creases(look.long_creases, 0.04, 0.12, look.crease_half_width_m,
                             look.crease_amplitude, rng);
      crinkle[l].add_creases(look.medium_creases, 0.015, 0.04, look.crease_half_width_m,
                             0.6 * look.crease_amplitude, rng);
      crinkle[l].finish();
    }
    crinkle_ready = true;
  }
  cv::Mat noise;  // CV_32FC3 sensor noise field, sigma look.noise_sigma
  cv::Mat sheen;  // CV_32FC1 the mat's grey sheen per pixel (FilmLook::mat_sheen), made once
  void ensure_sheen() {
    if (!sheen.empty()) return;
    sheen.create(H, W, CV_32FC1);
    const Eigen::Matrix3d R_WC = camera.X_WC().linear();
    const auto& K = camera.intrinsics();
    const double grazing_centre =
        1.0 - std::abs(R_WC.col(2).z());  // at the image centre: no change
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const Eigen::Vector3d d_W =
            R_WC * Eigen::Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
        sheen.at<float>(v, u) = static_cast<float>(
            look.mat_sheen * (1.0 - std::abs(d_W.z()) / d_W.norm() - grazing_centre));
      }
    // The cloth's gentle undulation: smooth value noise (two octaves, the finer at half the
    // wavelength and 0.4 of the amplitude) scaling the mat's brightness by 1 + mat_shading x it.
    mat_shade.create(H, W, CV_32FC1);
    const double f = 1.0 / (look.mat_shading_wavelength_m * 2200.0);  // 22 px/cm at the table
    const std::uint64_t s = world.config().seed * 131 + 17;
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const double n = (value_noise(u * f, v * f, s) - 0.5) +
                         0.4 * (value_noise(2 * u * f, 2 * v * f, s + 1) - 0.5);
        mat_shade.at<float>(v, u) = static_cast<float>(1.0 + look.mat_shading * 2.0 * n);
      }
  }
  cv::Mat
      mat_shade;  // CV_32FC1 the mat cloth's brightness factor per pixel (FilmLook::mat_shading)
  void ensure_noise() {
    if (!noise.empty()) return;
    noise.create(H, W, CV_32FC3);
    cv::RNG r(0x5EED5EEDull + world.config().seed);
    // Luma noise (the same in all channels) plus chroma noise in Cb and Cr (BT.601), which leaves
    // the grey level unchanged: the colour stream is YUYV, so the chroma is shared by pixel pairs
    // along a row (FilmLook::noise_sigma, noise_chroma_sigma).
    cv::Mat luma(H, W, CV_32FC1), cb(H, (W + 1) / 2, CV_32FC1), cr(H, (W + 1) / 2, CV_32FC1);
    r.fill(luma, cv::RNG::NORMAL, 0.0, look.noise_sigma);
    r.fill(cb, cv::RNG::NORMAL, 0.0, look.noise_chroma_sigma);
    r.fill(cr, cv::RNG::NORMAL, 0.0, look.noise_chroma_sigma);
    if (look.noise_chroma_yuv == 0) {  // independent per channel instead (no chroma subsampling)
      r.fill(noise, cv::RNG::NORMAL, 0.0, look.noise_chroma_sigma);
      cv::Mat luma3;
      cv::merge(std::vector<cv::Mat>{luma, luma, luma}, luma3);
      noise += luma3;
      return;
    }
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const float y = luma.at<float>(v, u), b = cb.at<float>(v, u / 2),
                    c = cr.at<float>(v, u / 2);
        noise.at<cv::Vec3f>(v, u) =
            cv::Vec3f(y + 1.772f * b, y - 0.344136f * b - 0.714136f * c, y + 1.402f * c);
      }
  }
  explicit Impl(const World& w)
      : world(w),
        W(w.config().camera.width_px),
        H(w.config().camera.height_px),
        camera(make_camera_model(w.config().camera, -0.015)) {
    mjv_defaultScene(&scn);
    mjr_defaultContext(&con);
    mjv_defaultOption(&opt);
    mjv_defaultCamera(&cam);
    mjv_makeScene(w.model(), &scn, 3000);
    mjr_makeContext(w.model(), &con, mjFONTSCALE_100);
    mjr_setBuffer(mjFB_OFFSCREEN, &con);
    cam.type = mjCAMERA_FIXED;
    cam.fixedcamid = mj_name2id(w.model(), mjOBJ_CAMERA, "rgbd");
    opt.geomgroup[3] = 0;  // film particles are drawn by the film pass
    opt.flags[mjVIS_TENDON] = 0;
    for (int g = 0; g < mjNGROUP; ++g) opt.sitegroup[g] = 0;
  }
  ~Impl() {
    mjr_freeContext(&con);
    mjv_freeScene(&scn);
  }
};

Renderer::Renderer(const World& world) : Renderer(world, world.config().look) {}
Renderer::Renderer(const World& world, const FilmLook& look) : impl_(nullptr) {
  look.validate();
  impl_ = std::make_unique<Impl>(world);
  impl_->look = look;
}
Renderer::~Renderer() = default;

RenderedFrame Renderer::render(std::uint64_t noise_seed) {
  auto& I = *impl_;
  const mjModel* m = I.world.model();
  mjData* d = const_cast<mjData*>(I.world.data());
  I.egl.make_current();
  const mjrRect vp{0, 0, I.W, I.H};
  std::mt19937_64 rng(noise_seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  // 1. The scene without the film: colour and depth.
  I.scn.flags[mjRND_SEGMENT] = 0;
  I.scn.flags[mjRND_IDCOLOR] = 0;
  mjv_updateScene(m, d, &I.opt, nullptr, &I.cam, mjCAT_ALL, &I.scn);
  // The key light (the MJCF's only shadow-casting light) where the look puts it.
  const Eigen::Vector3d key_dir = I.look.key_light_dir.normalized();
  for (int k = 0; k < I.scn.nlight; ++k) {
    mjvLight& L = I.scn.lights[k];
    if (!L.castshadow || L.headlight) continue;
    for (int c = 0; c < 3; ++c) {
      L.pos[c] = static_cast<float>(I.look.key_light_pos_m[c]);
      L.dir[c] = static_cast<float>(key_dir[c]);
    }
  }
  const int ball_geom = mj_name2id(m, mjOBJ_GEOM, "ball");
  for (int k = 0; k < I.scn.ngeom; ++k) {
    mjvGeom& g = I.scn.geoms[k];
    if (g.objtype != mjOBJ_GEOM || g.objid != ball_geom) continue;
    for (int ch = 0; ch < 3; ++ch) g.rgba[ch] = static_cast<float>(I.look.ball_bgr[2 - ch]);
    g.emission = static_cast<float>(I.look.ball_emission);
    g.specular = static_cast<float>(I.look.ball_specular);
  }
  mjr_render(vp, &I.scn, &I.con);
  cv::Mat rgb(I.H, I.W, CV_8UC3), depth_buf(I.H, I.W, CV_32FC1);
  mjr_readPixels(rgb.ptr<unsigned char>(), depth_buf.ptr<float>(), vp, &I.con);
  // 2. Segmentation pass.
  I.scn.flags[mjRND_SEGMENT] = 1;
  I.scn.flags[mjRND_IDCOLOR] = 1;
  mjv_updateScene(m, d, &I.opt, nullptr, &I.cam, mjCAT_ALL, &I.scn);
  mjr_render(vp, &I.scn, &I.con);
  cv::Mat segrgb(I.H, I.W, CV_8UC3);
  mjr_readPixels(segrgb.ptr<unsigned char>(), nullptr, vp, &I.con);
  I.scn.flags[mjRND_SEGMENT] = 0;
  I.scn.flags[mjRND_IDCOLOR] = 0;
  cv::flip(rgb, rgb, 0);
  cv::flip(depth_buf, depth_buf, 0);
  cv::flip(segrgb, segrgb, 0);
  RenderedFrame out;
  cv::cvtColor(rgb, out.color_bgr, cv::COLOR_RGB2BGR);
  const double extent = m->stat.extent;
  const double znear = m->vis.map.znear * extent, zfar = m->vis.map.zfar * extent;
  out.depth_true_m = cv::Mat(I.H, I.W, CV_32FC1);
  out.seg = cv::Mat(I.H, I.W, CV_8UC1, cv::Scalar(kSegTable));
  const int mat_geom = mj_name2id(m, mjOBJ_GEOM, "mat");
  const int table_geom = mj_name2id(m, mjOBJ_GEOM, "table");
  cv::parallel_for_(cv::Range(0, I.H), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      for (int u = 0; u < I.W; ++u) {
        const float db = depth_buf.at<float>(v, u);
        out.depth_true_m.at<float>(v, u) =
            db >= 1.0f ? 0.0f : static_cast<float>(znear * zfar / (zfar - db * (zfar - znear)));
        const auto& c = segrgb.at<cv::Vec3b>(v, u);
        const int idx = c[0] + (c[1] << 8) + (c[2] << 16) - 1;
        if (idx < 0 || idx >= I.scn.ngeom) continue;
        const auto& g = I.scn.geoms[idx];
        if (g.objtype != mjOBJ_GEOM) continue;
        if (g.objid == mat_geom)
          out.seg.at<std::uint8_t>(v, u) = kSegMat;
        else if (g.objid == ball_geom)
          out.seg.at<std::uint8_t>(v, u) = kSegBall;
        else if (g.objid != table_geom)
          out.seg.at<std::uint8_t>(v, u) = kSegRobot;
      }
    }
  });
  out.seg_scene = out.seg.clone();
  // 3. The film, both layers, rasterised on the CPU with per-pixel crinkle shading.
  const auto& bag = I.world.bag_layout();
  const Eigen::Isometry3d X_CW = I.camera.X_WC().inverse();
  const auto& K = I.camera.intrinsics();
  const Eigen::Vector3d p_W_eye = I.camera.X_WC().translation();
  I.ensure_crinkle();
  // Lights for highlights: a few point lights high above (randomised per frame).
  std::vector<Eigen::Vector3d> lights;
  const int n_lights = 3 + static_cast<int>(U(rng) * 3);
  for (int l = 0; l < n_lights; ++l)
    lights.emplace_back(0.545 + 1.2 * (U(rng) - 0.5), 0.086 + 1.2 * (U(rng) - 0.5), 1.2 + U(rng));
  const double shininess =
      I.look.shininess_min + (I.look.shininess_max - I.look.shininess_min) * U(rng);
  const double exposure = 1.0 + 0.16 * (U(rng) - 0.5);
  const double spec_cutoff = std::exp(std::log(1e-4) / shininess);  // nh^shininess < 1e-4 below
  cv::Mat color_f;
  out.color_bgr.convertTo(color_f, CV_32FC3, exposure / 255.0);
  const FilmLook& look = I.look;
  {
    // The mat's colour changes between recorded frames (mostly its red: see FilmLook::mat_red_sd).
    const double z = std::clamp(std::normal_distribution<double>(0.0, 1.0)(rng), -2.5, 2.5);
    const float red = static_cast<float>(1.0 + look.mat_red_sd * z);
    // ... and it has a sheen growing toward grazing view (the image top): FilmLook::mat_sheen.
    I.ensure_sheen();
    cv::parallel_for_(cv::Range(0, I.H), [&](const cv::Range& rows) {
      for (int v = rows.start; v < rows.end; ++v) {
        cv::Vec3f* row = color_f.ptr<cv::Vec3f>(v);
        const std::uint8_t* srow = out.seg_scene.ptr<std::uint8_t>(v);
        const float* sh = I.sheen.ptr<float>(v);
        const float* shade = I.mat_shade.ptr<float>(v);
        for (int u = 0; u < I.W; ++u) {
          if (srow[u] != kSegMat) continue;
          row[u][2] *= red;
          for (int ch = 0; ch < 3; ++ch) row[u][ch] = row[u][ch] * shade[u] + sh[u];
        }
      }
    });
  }
  const Eigen::Vector3d tint = look.tint_bgr, zip_tint = look.zip_tint_bgr;
  const double y_zip = 0.5 * I.world.config().bag_params.size_y_m - look.zip_inset_m;
  const double half_x = 0.5 * I.world.config().bag_params.size_x_m,
               half_y = 0.5 * I.world.config().bag_params.size_y_m;
  // Triangles in drawing order (bottom layer first), projected once.
  struct Tri {
    Eigen::Vector3d P[3];
    double zc[3];
    Eigen::Vector2d uv[3], bagxy[3];
    Eigen::Vector3d n;
    Eigen::Vector3d N[3];  // the film's smooth normals at the corners (FilmBend)
    double bend[3];        // how much crinkle the film carries at the corners [0, 1]
    double fold[3];        // fold-line strength of the edge opposite each corner [0, 1]
    double height_m[3];    // the triangle's height from each corner to the opposite edge [m]
    double area;
    int u0, u1, v0, v1;
    bool top;
  };
  std::vector<Tri> tris;
  tris.reserve(4 * bag.nodes_x * bag.nodes_y);
  const FilmBend film_bend = film_bend_of(I.world, look);
  const auto grid_triangles = film_grid_triangles(bag.nodes_x, bag.nodes_y);
  for (FilmLayer layer : {FilmLayer::kBottom, FilmLayer::kTop}) {
    const int li = layer == FilmLayer::kTop ? 1 : 0;
    // g: the node's index in the layer's grid (its bend field's), t: the film particle's.
    for (const auto& g : grid_triangles) {
      const std::array<int, 3> t = layer_particles(bag, g, layer);
      Tri T;
      bool ok = true;
      for (int k = 0; k < 3; ++k) {
        T.N[k] = film_bend.normal[li][g[k]];
        T.bend[k] = film_bend.amount[li][g[k]];
        T.P[k] = I.world.film_position_W(t[k]);
        const Eigen::Vector3d Pc = X_CW * T.P[k];
        if (Pc.z() < 0.05) ok = false;
        T.zc[k] = Pc.z();
        T.uv[k] = {K.fx * Pc.x() / Pc.z() + K.cx, K.fy * Pc.y() / Pc.z() + K.cy};
        T.bagxy[k] = {bag.nodes[t[k]].x_m, bag.nodes[t[k]].y_m};
      }
      if (!ok) continue;
      T.n = (T.P[1] - T.P[0]).cross(T.P[2] - T.P[0]);
      if (T.n.norm() < 1e-12) continue;
      for (int k = 0; k < 3; ++k) {
        const int a = (k + 1) % 3, b = (k + 2) % 3;
        T.height_m[k] = T.n.norm() / std::max(1e-9, (T.P[b] - T.P[a]).norm());
        const auto& edges = film_bend.fold_edges;
        const auto it = edges.find(std::minmax(t[a], t[b]));
        T.fold[k] = it == edges.end() ? 0.0 : it->second;
      }
      T.n.normalize();
      if (T.n.dot(p_W_eye - T.P[0]) < 0) T.n = -T.n;
      const auto& uv = T.uv;
      T.area =
          (uv[1] - uv[0]).x() * (uv[2] - uv[0]).y() - (uv[1] - uv[0]).y() * (uv[2] - uv[0]).x();
      if (std::abs(T.area) < 1e-9) continue;
      T.u0 = std::max(0, static_cast<int>(std::floor(std::min({uv[0].x(), uv[1].x(), uv[2].x()}))));
      T.u1 = std::min(I.W - 1,
                      static_cast<int>(std::ceil(std::max({uv[0].x(), uv[1].x(), uv[2].x()}))));
      T.v0 = std::max(0, static_cast<int>(std::floor(std::min({uv[0].y(), uv[1].y(), uv[2].y()}))));
      T.v1 = std::min(I.H - 1,
                      static_cast<int>(std::ceil(std::max({uv[0].y(), uv[1].y(), uv[2].y()}))));
      if (T.u0 > T.u1 || T.v0 > T.v1) continue;
      T.top = layer == FilmLayer::kTop;
      tris.push_back(T);
    }
  }
  // Shading in horizontal bands, in parallel: each band draws every triangle in the same order,
  // so a pixel sees the same sequence of layers as a serial pass (the frame does not depend on
  // the number of threads).
  // The film's haze also varies smoothly over the bag (thicker and thinner, more or less milky),
  // flat film included: FilmLook::haze_variation over haze_wavelength_m, in the bag's coordinates.
  const double haze_f = 1.0 / look.haze_wavelength_m;
  const Eigen::Vector3d p_W_ball = I.world.ball_position_W();
  const double ball_radius_m = I.world.config().bag_params.ball_radius_m;
  const std::uint64_t haze_seed = I.world.config().seed * 977 + 3;
  const int band_rows = 16;
  const int n_bands = (I.H + band_rows - 1) / band_rows;
  cv::parallel_for_(cv::Range(0, n_bands), [&](const cv::Range& range) {
    for (int band = range.start; band < range.end; ++band) {
      const int bv0 = band * band_rows, bv1 = std::min(I.H - 1, bv0 + band_rows - 1);
      for (const Tri& T : tris) {
        const int v0 = std::max(T.v0, bv0), v1 = std::min(T.v1, bv1);
        if (v0 > v1) continue;
        const CrinkleMap& cm = I.crinkle[T.top ? 1 : 0];
        const auto& uv = T.uv;
        for (int v = v0; v <= v1; ++v) {
          float* drow = out.depth_true_m.ptr<float>(v);
          cv::Vec3f* crow = color_f.ptr<cv::Vec3f>(v);
          std::uint8_t* srow = out.seg.ptr<std::uint8_t>(v);
          for (int u = T.u0; u <= T.u1; ++u) {
            const Eigen::Vector2d p(u, v);
            const double w0 =
                ((uv[1] - p).x() * (uv[2] - p).y() - (uv[1] - p).y() * (uv[2] - p).x()) / T.area;
            const double w1 =
                ((uv[2] - p).x() * (uv[0] - p).y() - (uv[2] - p).y() * (uv[0] - p).x()) / T.area;
            const double w2 = 1 - w0 - w1;
            if (w0 < 0 || w1 < 0 || w2 < 0) continue;
            const double zc = w0 * T.zc[0] + w1 * T.zc[1] + w2 * T.zc[2];
            float& dz = drow[u];
            if (dz > 0 && zc > dz + 0.002) continue;  // behind the ball or the arm
            const Eigen::Vector2d b = w0 * T.bagxy[0] + w1 * T.bagxy[1] + w2 * T.bagxy[2];
            const Eigen::Vector3d pw = w0 * T.P[0] + w1 * T.P[1] + w2 * T.P[2];
            // Crinkle: the normal perturbed by the gradient of ridged noise in bag coordinates
            // (precomputed map, bilinear).
            float c0, gx, gy;
            cm.sample(b.x(), b.y(), c0, gx, gy);
            // The film's smooth normal, turned to the camera's side of this triangle, and the
            // crinkle where the film bends (FilmBend).
            Eigen::Vector3d ns = w0 * T.N[0] + w1 * T.N[1] + w2 * T.N[2];
            if (ns.dot(T.n) < 0) ns = -ns;
            ns = ns.norm() > 1e-6 && look.smooth_normals > 0 ? ns.normalized() : T.n;
            // Film stretched over the ball is taut: no crinkle, no fold lines
            // (FilmLook::ball_taut_m).
            const double taut =
                look.ball_taut_m > 0
                    ? std::clamp(1 - ((pw - p_W_ball).norm() - ball_radius_m) / look.ball_taut_m,
                                 0.0, 1.0)
                    : 0.0;
            const double bend = (w0 * T.bend[0] + w1 * T.bend[1] + w2 * T.bend[2]) * (1 - taut);
            const Eigen::Vector3d nn =
                (ns - bend * look.crinkle_gain_m * Eigen::Vector3d(gx, gy, 0)).normalized();
            const Eigen::Vector3d view = (p_W_eye - pw).normalized();
            const double cosv = std::clamp(nn.dot(view), 0.05, 1.0);
            const double om = 1 - cosv, om2 = om * om;
            const double F = 0.05 + 0.95 * om2 * om2 * om;
            const double haze = std::clamp(
                look.haze * (1 + 0.9 * (1 / cosv - 1)) *
                    (1 + bend * look.haze_crinkle * (c0 - 0.5)) *
                    (1 + 2 * look.haze_variation *
                             (value_noise(b.x() * haze_f, b.y() * haze_f, haze_seed) - 0.5)),
                0.0, 0.92);
            double spec = 0;
            for (const auto& L : lights) {
              const Eigen::Vector3d h = ((L - pw).normalized() + view).normalized();
              const double nh = nn.dot(h);
              if (nh > spec_cutoff) spec += std::pow(nh, shininess);  // below: < 1e-4, invisible
            }
            cv::Vec3f& px = crow[u];
            // The zip strip's share at this point: 1 inside, falling smoothly to 0 over
            // zip_edge_m outside each border (0: a sharp border).
            const double zip_out = std::abs(b.y() - y_zip) - 0.5 * look.zip_width_m;
            const double zip_x =
                zip_out <= 0
                    ? 1.0
                    : (look.zip_edge_m > 0 ? std::max(0.0, 1 - zip_out / look.zip_edge_m) : 0.0);
            const double zip = zip_x * zip_x * (3 - 2 * zip_x);
            // The flat flange outside the seal is clearer than the crinkled bag.
            const double rim = std::min(half_x - std::abs(b.x()), half_y - std::abs(b.y()));
            const double clear =
                look.rim_width_m > 0 ? std::clamp(rim / look.rim_width_m, 0.0, 1.0) : 1.0;
            const double hz =
                zip * std::max(haze, look.zip_haze) + (1 - zip) * haze * (0.35 + 0.65 * clear);
            // The key light's share of the scattered light, lost where the ball shades the film.
            double shade = 1;
            if (look.key_light_shadow > 0) {
              const Eigen::Vector3d to_light = (look.key_light_pos_m - pw).normalized();
              const Eigen::Vector3d c = p_W_ball - pw;
              const double along = c.dot(to_light);
              if (along > 0) {
                const double miss = (c - along * to_light).norm() / ball_radius_m;
                const double x = std::clamp((1.25 - miss) / 0.5, 0.0, 1.0);
                shade = 1 - look.key_light_shadow * x * x * (3 - 2 * x);
              }
            }
            const Eigen::Vector3d tc = shade * (zip * zip_tint + (1 - zip) * tint);
            double line = 0;  // the fold lines along the triangle's edges
            if (look.fold_line_dark > 0) {
              const double w[3] = {w0, w1, w2};
              for (int k = 0; k < 3; ++k) {
                const double d = w[k] * T.height_m[k] / look.fold_line_width_m;
                line = std::max(line, T.fold[k] * std::exp(-0.5 * d * d));
              }
              line *= 1 - taut;  // film taut over the ball has no folds
            }
            const double fold = (1 - look.fold_line_dark * line) *
                                (1 - look.fold_shade * std::max(0.0, bend - look.crinkle_floor) /
                                         std::max(1e-9, 1 - look.crinkle_floor));
            for (int ch = 0; ch < 3; ++ch)
              px[ch] = static_cast<float>(fold * ((1 - F) * (1 - hz) * px[ch] + hz * tc[ch] +
                                                  F * look.reflection + look.specular * spec));
            if (T.top || dz == 0 || zc < dz) dz = static_cast<float>(zc);
            srow[u] = kSegFilm;
          }
        }
      }
    }
  });
  if (look.blur_sigma_px > 0)
    cv::GaussianBlur(color_f, color_f, cv::Size(0, 0), look.blur_sigma_px);
  // Sensor noise: a noise field made once per renderer, shifted by a random offset
  // each frame (drawing 2.8 M normal samples per frame cost 10-20 ms).
  cv::RNG cvrng(noise_seed);
  I.ensure_noise();
  const cv::Vec3f white_level(static_cast<float>(look.white_level_bgr[0]),
                              static_cast<float>(look.white_level_bgr[1]),
                              static_cast<float>(look.white_level_bgr[2]));
  {
    const int du = static_cast<int>(cvrng.uniform(0, I.W)),
              dv = static_cast<int>(cvrng.uniform(0, I.H));
    cv::parallel_for_(cv::Range(0, I.H), [&](const cv::Range& rr) {
      for (int v = rr.start; v < rr.end; ++v) {
        cv::Vec3f* row = color_f.ptr<cv::Vec3f>(v);
        const cv::Vec3f* nrow = I.noise.ptr<cv::Vec3f>((v + dv) % I.H);
        for (int u = 0; u < I.W; ++u) {
          row[u] += nrow[(u + du) % I.W];
          for (int c = 0; c < 3; ++c) row[u][c] = std::min(row[u][c], white_level[c]);
        }
      }
    });
  }
  color_f.convertTo(out.color_bgr, CV_8UC3, 255.0);
  // 4. Depth sensor: clustered returns from thresholded low-resolution noise (few on film).
  cv::Mat low(I.H / 8, I.W / 8, CV_32FC1);
  cvrng.fill(low, cv::RNG::NORMAL, 0.0, 1.0);
  cv::GaussianBlur(low, low, cv::Size(0, 0), 1.0);
  {
    cv::Scalar mean, sd;
    cv::meanStdDev(low, mean, sd);
    low = (low - mean[0]) / std::max(sd[0], 1e-9);
  }
  cv::Mat up;
  cv::resize(low, up, out.depth_true_m.size(), 0, 0, cv::INTER_LINEAR);
  out.depth_sensor_m = cv::Mat::zeros(I.H, I.W, CV_32FC1);
  for (int v = 0; v < I.H; ++v) {
    for (int u = 0; u < I.W; ++u) {
      const float z = out.depth_true_m.at<float>(v, u);
      if (z <= 0) continue;
      const bool film = out.seg.at<std::uint8_t>(v, u) == kSegFilm;
      // About 15 % returns: the upper tail of unit noise, a little rarer on film and lower down.
      const float thr = (film ? 1.15f : 0.95f) + 0.25f * static_cast<float>(v) / I.H;
      if (up.at<float>(v, u) > thr)
        out.depth_sensor_m.at<float>(v, u) =
            std::max(0.0f, z + static_cast<float>(cvrng.gaussian(0.012)));
    }
  }
  return out;
}

}  // namespace clearbag::sim
