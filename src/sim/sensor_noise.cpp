// The RGB-D sensor noise of the simulated camera (sim/sensor_noise.hpp).
#include "clearbag/sim/sensor_noise.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "clearbag/core/errors.hpp"

namespace clearbag::sim {

void SensorNoiseConfig::validate() const {
  auto bad = [](const std::string& what) { throw ConfigError("SensorNoiseConfig." + what); };
  if (!(color_sigma >= 0) || !std::isfinite(color_sigma))
    bad("color_sigma: expected >= 0 grey levels");
  if (!(depth_sigma_m >= 0) || !std::isfinite(depth_sigma_m)) bad("depth_sigma_m: expected >= 0 m");
  if (!(depth_dropout >= 0 && depth_dropout <= 1)) bad("depth_dropout: expected [0, 1]");
}

namespace {

/// Standard normal quantiles at the midpoints (k + 0.5) / 65536 of 65536 equal-probability bins
/// (|z| <= 4.33): a 16-bit uniform draw indexes it to give a normal draw. Built once per process.
const std::vector<double>& normal_quantiles() {
  static const std::vector<double> table = [] {
    std::vector<double> t(kNoiseTableSize);
    for (int k = 0; k < kNoiseTableSize; ++k) {
      const double p = (k + 0.5) / kNoiseTableSize;
      // Acklam's rational approximation, then one Halley step on erfc (error ~1e-15).
      static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
      static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
      static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00,  2.938163982698783e+00};
      static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
      double x;
      if (p < 0.02425) {
        const double q = std::sqrt(-2 * std::log(p));
        x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
            ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
      } else if (p > 1 - 0.02425) {
        const double q = std::sqrt(-2 * std::log(1 - p));
        x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
            ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
      } else {
        const double q = p - 0.5, r = q * q;
        x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
            (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
      }
      const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
      const double u = e * std::sqrt(2 * M_PI) * std::exp(x * x / 2);
      t[k] = x - u / (1 + x * u / 2);
    }
    return t;
  }();
  return table;
}

/// xoshiro256** (Blackman and Vigna): 64 random bits a call, seeded by splitmix64.
struct Xoshiro256 {
  std::uint64_t s[4];
  explicit Xoshiro256(std::uint64_t seed) {
    for (auto& w : s) {
      std::uint64_t z = (seed += 0x9e3779b97f4a7c15ULL);
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      w = z ^ (z >> 31);
    }
  }
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t operator()() {
    const std::uint64_t r = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return r;
  }
};

}  // namespace

void SensorNoiseBuffers::prepare(double color_sigma, double depth_sigma_m) {
  if (color_sigma == color_sigma_ && depth_sigma_m == depth_sigma_m_ && !color_table.empty())
    return;
  const std::vector<double>& z = normal_quantiles();
  color_table.resize(kNoiseTableSize);
  depth_table.resize(kNoiseTableSize);
  for (int k = 0; k < kNoiseTableSize; ++k) {
    color_table[k] =
        static_cast<std::int16_t>(std::lround(std::clamp(color_sigma * z[k], -32767.0, 32767.0)));
    depth_table[k] = static_cast<float>(depth_sigma_m * z[k]);
  }
  color_sigma_ = color_sigma;
  depth_sigma_m_ = depth_sigma_m;
}

RgbdFrame with_sensor_noise(const RgbdFrame& b, const SensorNoiseConfig& c, cv::RNG& rng,
                            SensorNoiseBuffers& buf) {
  RgbdFrame f = b;
  if (b.color_bgr.type() != CV_8UC3 || (b.has_depth() && b.depth_m.type() != CV_32FC1))
    throw InputError("sensor noise: expected a CV_8UC3 colour image and CV_32FC1 depth");
  buf.prepare(c.color_sigma, c.depth_sigma_m);
  // The frame's own stream: 64 bits from rng seed a fast generator; every colour channel takes 16
  // fresh bits (a normal draw by the quantile table), every depth pixel 32 (noise and dropout).
  std::uint64_t seed = static_cast<std::uint64_t>(rng.next()) << 32;
  seed |= rng.next();
  Xoshiro256 gen(seed);
  const std::int16_t* ctab = buf.color_table.data();
  // Fresh images: `f = b` shares b's pixels, and writing into them (as create() on the shared
  // header would) adds every frame's noise to the base render: a random walk, not fresh noise.
  f.color_bgr = cv::Mat(b.color_bgr.size(), CV_8UC3);
  const int ncol = b.color_bgr.cols * 3;
  for (int v = 0; v < b.color_bgr.rows; ++v) {
    const std::uint8_t* src = b.color_bgr.ptr<std::uint8_t>(v);
    std::uint8_t* dst = f.color_bgr.ptr<std::uint8_t>(v);
    int u = 0;
    for (; u + 4 <= ncol; u += 4) {
      const std::uint64_t r = gen();
      for (int j = 0; j < 4; ++j)
        dst[u + j] = cv::saturate_cast<std::uint8_t>(src[u + j] + ctab[(r >> (16 * j)) & 0xffff]);
    }
    if (u < ncol) {
      const std::uint64_t r = gen();
      for (int j = 0; u < ncol; ++u, ++j)
        dst[u] = cv::saturate_cast<std::uint8_t>(src[u] + ctab[(r >> (16 * j)) & 0xffff]);
    }
  }
  if (b.has_depth()) {
    const float* dtab = buf.depth_table.data();
    // Dropped when the 16-bit uniform draw k (k / 65536 in [0, 1)) is below the dropout share.
    const std::uint32_t drop_below =
        static_cast<std::uint32_t>(std::ceil(c.depth_dropout * kNoiseTableSize));
    f.depth_m = cv::Mat(b.depth_m.size(), CV_32FC1);
    for (int v = 0; v < b.depth_m.rows; ++v) {
      const float* d = b.depth_m.ptr<float>(v);
      float* out = f.depth_m.ptr<float>(v);
      std::uint64_t r = 0;
      for (int u = 0; u < b.depth_m.cols; ++u) {
        if ((u & 1) == 0) r = gen();
        const std::uint32_t bits = static_cast<std::uint32_t>(r >> (32 * (u & 1)));
        const float z = d[u] + dtab[bits & 0xffff];
        out[u] = (d[u] > 0.f && (bits >> 16) >= drop_below) ? (z > 0.f ? z : 0.f) : 0.f;
      }
    }
  }
  return f;
}

}  // namespace clearbag::sim
