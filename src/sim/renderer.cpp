#include "clearbag/sim/renderer.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>

#include "clearbag/sim/camera_setup.hpp"

namespace clearbag::sim {

namespace {

// Smooth value noise in the bag's own coordinates (for crinkle that moves with the film).
double hash2(int x, int y, std::uint64_t s) {
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull ^
                    static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full ^ s * 0x165667B19E3779F9ull;
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 32;
  return (h & 0xFFFFFF) / double(0xFFFFFF);
}
double value_noise(double u, double v, std::uint64_t s) {
  const int x = static_cast<int>(std::floor(u)), y = static_cast<int>(std::floor(v));
  const double fx = u - x, fy = v - y;
  const double sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
  const double a = hash2(x, y, s), b = hash2(x + 1, y, s), c = hash2(x, y + 1, s), d = hash2(x + 1, y + 1, s);
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}
// Ridged multi-octave crinkle [-1, 1] at wavelengths 20/10/5/2.5 mm (u, v in metres).
double crinkle(double u, double v, std::uint64_t s) {
  double sum = 0, amp = 1, norm = 0;
  double f = 1.0 / 0.04;
  for (int o = 0; o < 4; ++o) {
    sum += amp * (1.0 - 2.0 * std::abs(value_noise(u * f, v * f, s + o) - 0.5) * 2.0);
    norm += amp;
    amp *= 0.6;
    f *= 2;
  }
  return sum / norm;
}

}  // namespace

struct Renderer::Impl {
  const World& world;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  mjvScene scn;
  mjrContext con;
  mjvOption opt;
  mjvCamera cam;
  int W, H;
  PinholeCameraModel camera;
  explicit Impl(const World& w)
      : world(w),
        W(w.config().camera.width_px),
        H(w.config().camera.height_px),
        camera(make_camera_model(w.config().camera, -0.015)) {
    auto get_platform_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!get_platform_display) throw std::runtime_error("clearbag sim renderer: no eglGetPlatformDisplayEXT");
    display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display == EGL_NO_DISPLAY || !eglInitialize(display, nullptr, nullptr))
      throw std::runtime_error("clearbag sim renderer: cannot open the EGL surfaceless display");
    const EGLint attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_DEPTH_SIZE, 24,
                              EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig cfg;
    EGLint n = 0;
    if (!eglChooseConfig(display, attribs, &cfg, 1, &n) || n < 1)
      throw std::runtime_error("clearbag sim renderer: no EGL config");
    eglBindAPI(EGL_OPENGL_API);
    context = eglCreateContext(display, cfg, EGL_NO_CONTEXT, nullptr);
    if (context == EGL_NO_CONTEXT || !eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context))
      throw std::runtime_error("clearbag sim renderer: cannot make an EGL context current");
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
    if (display != EGL_NO_DISPLAY) {
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      if (context != EGL_NO_CONTEXT) eglDestroyContext(display, context);
      eglTerminate(display);
    }
  }
};

Renderer::Renderer(const World& world) : impl_(std::make_unique<Impl>(world)) {}
Renderer::~Renderer() = default;

RenderedFrame Renderer::render(std::uint64_t noise_seed) {
  auto& I = *impl_;
  const mjModel* m = I.world.model();
  mjData* d = const_cast<mjData*>(I.world.data());
  eglMakeCurrent(I.display, EGL_NO_SURFACE, EGL_NO_SURFACE, I.context);
  const mjrRect vp{0, 0, I.W, I.H};
  std::mt19937_64 rng(noise_seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  // 1. The scene without the film: colour and depth.
  I.scn.flags[mjRND_SEGMENT] = 0;
  I.scn.flags[mjRND_IDCOLOR] = 0;
  mjv_updateScene(m, d, &I.opt, nullptr, &I.cam, mjCAT_ALL, &I.scn);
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
  const int ball_geom = mj_name2id(m, mjOBJ_GEOM, "ball");
  const int table_geom = mj_name2id(m, mjOBJ_GEOM, "table");
  for (int v = 0; v < I.H; ++v) {
    for (int u = 0; u < I.W; ++u) {
      const float db = depth_buf.at<float>(v, u);
      out.depth_true_m.at<float>(v, u) =
          db >= 1.0f ? 0.0f : static_cast<float>(znear * zfar / (zfar - db * (zfar - znear)));
      const auto& c = segrgb.at<cv::Vec3b>(v, u);
      const int idx = c[0] + (c[1] << 8) + (c[2] << 16) - 1;
      if (idx < 0 || idx >= I.scn.ngeom) continue;
      const auto& g = I.scn.geoms[idx];
      if (g.objtype != mjOBJ_GEOM) continue;
      if (g.objid == mat_geom) out.seg.at<std::uint8_t>(v, u) = kSegMat;
      else if (g.objid == ball_geom) out.seg.at<std::uint8_t>(v, u) = kSegBall;
      else if (g.objid != table_geom) out.seg.at<std::uint8_t>(v, u) = kSegRobot;
    }
  }
  out.seg_scene = out.seg.clone();
  // 3. The film, both layers, rasterised on the CPU with per-pixel crinkle shading.
  const auto& bag = I.world.bag_layout();
  const Eigen::Isometry3d X_CW = I.camera.X_WC().inverse();
  const auto& K = I.camera.intrinsics();
  const Eigen::Vector3d p_W_eye = I.camera.X_WC().translation();
  const std::uint64_t crinkle_seed = I.world.config().seed * 31 + 7;
  // Lights for highlights: a few point lights high above (randomised per frame).
  std::vector<Eigen::Vector3d> lights;
  const int n_lights = 3 + static_cast<int>(U(rng) * 3);
  for (int l = 0; l < n_lights; ++l)
    lights.emplace_back(0.545 + 1.2 * (U(rng) - 0.5), 0.086 + 1.2 * (U(rng) - 0.5), 1.2 + U(rng));
  const double shininess = 30 + 250 * U(rng);
  const double exposure = 1.0 + 0.16 * (U(rng) - 0.5);
  cv::Mat color_f;
  out.color_bgr.convertTo(color_f, CV_32FC3, exposure / 255.0);
  const Eigen::Vector3d tint(0.86, 0.78, 0.93), zip_tint(0.55, 0.35, 0.92);  // BGR
  for (FilmLayer layer : {FilmLayer::kBottom, FilmLayer::kTop}) {
    for (int j = 0; j + 1 < bag.nodes_y; ++j) {
      for (int i = 0; i + 1 < bag.nodes_x; ++i) {
        const int q[4] = {bag.index(i, j, layer), bag.index(i + 1, j, layer), bag.index(i + 1, j + 1, layer),
                          bag.index(i, j + 1, layer)};
        for (int tri = 0; tri < 2; ++tri) {
          const int t[3] = {q[0], q[tri == 0 ? 1 : 2], q[tri == 0 ? 2 : 3]};
          Eigen::Vector3d P[3], Pc[3];
          Eigen::Vector2d uv[3], bagxy[3];
          bool ok = true;
          for (int k = 0; k < 3; ++k) {
            P[k] = I.world.film_position_W(t[k]);
            Pc[k] = X_CW * P[k];
            if (Pc[k].z() < 0.05) ok = false;
            uv[k] = {K.fx * Pc[k].x() / Pc[k].z() + K.cx, K.fy * Pc[k].y() / Pc[k].z() + K.cy};
            bagxy[k] = {bag.nodes[t[k]].x_m, bag.nodes[t[k]].y_m};
          }
          if (!ok) continue;
          Eigen::Vector3d n = (P[1] - P[0]).cross(P[2] - P[0]);
          if (n.norm() < 1e-12) continue;
          n.normalize();
          if (n.dot(p_W_eye - P[0]) < 0) n = -n;
          const double area = (uv[1] - uv[0]).x() * (uv[2] - uv[0]).y() - (uv[1] - uv[0]).y() * (uv[2] - uv[0]).x();
          if (std::abs(area) < 1e-9) continue;
          const int u0 = std::max(0, static_cast<int>(std::floor(std::min({uv[0].x(), uv[1].x(), uv[2].x()}))));
          const int u1 = std::min(I.W - 1, static_cast<int>(std::ceil(std::max({uv[0].x(), uv[1].x(), uv[2].x()}))));
          const int v0 = std::max(0, static_cast<int>(std::floor(std::min({uv[0].y(), uv[1].y(), uv[2].y()}))));
          const int v1 = std::min(I.H - 1, static_cast<int>(std::ceil(std::max({uv[0].y(), uv[1].y(), uv[2].y()}))));
          const bool zip = bag.nodes[t[0]].zip || bag.nodes[t[1]].zip || bag.nodes[t[2]].zip;
          for (int v = v0; v <= v1; ++v) {
            for (int u = u0; u <= u1; ++u) {
              const Eigen::Vector2d p(u, v);
              const double w0 = ((uv[1] - p).x() * (uv[2] - p).y() - (uv[1] - p).y() * (uv[2] - p).x()) / area;
              const double w1 = ((uv[2] - p).x() * (uv[0] - p).y() - (uv[2] - p).y() * (uv[0] - p).x()) / area;
              const double w2 = 1 - w0 - w1;
              if (w0 < 0 || w1 < 0 || w2 < 0) continue;
              const double zc = w0 * Pc[0].z() + w1 * Pc[1].z() + w2 * Pc[2].z();
              float& dz = out.depth_true_m.at<float>(v, u);
              if (dz > 0 && zc > dz + 0.002) continue;  // behind the ball or the arm
              const Eigen::Vector2d b = w0 * bagxy[0] + w1 * bagxy[1] + w2 * bagxy[2];
              const Eigen::Vector3d pw = w0 * P[0] + w1 * P[1] + w2 * P[2];
              // Crinkle: perturb the normal by the gradient of ridged noise in bag coordinates.
              const double e = 0.0006;
              const std::uint64_t s = crinkle_seed + (layer == FilmLayer::kTop ? 100 : 0);
              const double c0 = crinkle(b.x(), b.y(), s);
              const double gx = (crinkle(b.x() + e, b.y(), s) - c0) / e;
              const double gy = (crinkle(b.x(), b.y() + e, s) - c0) / e;
              Eigen::Vector3d nn = (n - 0.004 * Eigen::Vector3d(gx, gy, 0)).normalized();
              const Eigen::Vector3d view = (p_W_eye - pw).normalized();
              const double cosv = std::clamp(nn.dot(view), 0.05, 1.0);
              const double F = 0.05 + 0.95 * std::pow(1 - cosv, 5);
              const double haze = std::min(0.92, 0.38 * (1 + 0.9 * (1 / cosv - 1)) * (0.8 + 0.4 * c0));
              double spec = 0;
              for (const auto& L : lights) {
                const Eigen::Vector3d h = ((L - pw).normalized() + view).normalized();
                spec += std::pow(std::max(0.0, nn.dot(h)), shininess);
              }
              cv::Vec3f& px = color_f.at<cv::Vec3f>(v, u);
              const Eigen::Vector3d& tc = zip ? zip_tint : tint;
              const double hz = zip ? std::max(haze, 0.55) : haze;
              for (int ch = 0; ch < 3; ++ch)
                px[ch] = static_cast<float>((1 - F) * (1 - hz) * px[ch] + hz * tc[ch] + F * 0.9 + 0.42 * spec);
              if (layer == FilmLayer::kTop || dz == 0 || zc < dz) dz = static_cast<float>(zc);
              out.seg.at<std::uint8_t>(v, u) = kSegFilm;
            }
          }
        }
      }
    }
  }
  cv::GaussianBlur(color_f, color_f, cv::Size(0, 0), 0.8);
  cv::Mat noise(color_f.size(), CV_32FC3);
  cv::RNG cvrng(noise_seed);
  cvrng.fill(noise, cv::RNG::NORMAL, 0.0, 3.0 / 255.0);
  color_f += noise;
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
        out.depth_sensor_m.at<float>(v, u) = std::max(0.0f, z + static_cast<float>(cvrng.gaussian(0.012)));
    }
  }
  return out;
}

SimCamera::SimCamera(const World& world, std::uint64_t seed) : world_(world), renderer_(world), seed_(seed) {}

std::optional<RgbdFrame> SimCamera::next_frame() {
  if (world_.status().unstable) return std::nullopt;
  const auto r = renderer_.render(seed_ * 1000003 + count_++);
  RgbdFrame f;
  f.color_bgr = r.color_bgr;
  f.depth_m = r.depth_sensor_m;
  f.stamp_s = world_.time_s();
  f.intrinsics = camera_intrinsics(world_.config().camera);
  f.camera_model = world_.camera_model();
  return f;
}

}  // namespace clearbag::sim
