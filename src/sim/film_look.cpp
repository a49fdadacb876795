// FilmLook's validation, its text forms and the film's bend field (film_look.hpp).
#include "clearbag/sim/film_look.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

#include "clearbag/core/errors.hpp"
#include "clearbag/core/number_text.hpp"

namespace clearbag::sim {

std::vector<std::array<int, 3>> film_grid_triangles(int nx, int ny) {
  std::vector<std::array<int, 3>> tri;
  if (nx < 2 || ny < 2) return tri;
  tri.reserve(2 * static_cast<std::size_t>(nx - 1) * (ny - 1));
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const int q[4] = {j * nx + i, j * nx + i + 1, (j + 1) * nx + i + 1, (j + 1) * nx + i};
      tri.push_back({q[0], q[1], q[2]});
      tri.push_back({q[0], q[2], q[3]});
    }
  return tri;
}

FilmBendField film_bend_field(const std::vector<Eigen::Vector3d>& p_W, int nx, int ny,
                              const FilmLook& look) {
  if (nx < 2 || ny < 2 || p_W.size() != static_cast<std::size_t>(nx) * ny)
    throw InputError("film_bend_field: expected nx * ny >= 2 x 2 positions");
  FilmBendField b;
  auto& N = b.normal;
  N.assign(p_W.size(), Eigen::Vector3d::Zero());
  const std::vector<std::array<int, 3>> tri = film_grid_triangles(nx, ny);
  std::vector<Eigen::Vector3d> tri_n;
  tri_n.reserve(tri.size());
  for (const auto& g : tri) {
    const Eigen::Vector3d n = (p_W[g[1]] - p_W[g[0]]).cross(p_W[g[2]] - p_W[g[0]]);
    for (int k : g) N[k] += n;  // area-weighted
    tri_n.push_back(n.norm() > 1e-12 ? n.normalized() : Eigen::Vector3d::UnitZ());
  }
  for (auto& n : N) n = n.norm() > 1e-12 ? n.normalized() : Eigen::Vector3d::UnitZ();
  std::vector<double> max_angle(N.size(), 0.0);
  for (std::size_t t = 0; t < tri.size(); ++t)
    for (int k : tri[t])
      max_angle[k] = std::max(max_angle[k], std::acos(std::clamp(N[k].dot(tri_n[t]), -1.0, 1.0)));
  b.amount.resize(N.size());
  for (std::size_t k = 0; k < N.size(); ++k) {
    const double x = std::clamp(max_angle[k] / look.bend_full_rad, 0.0, 1.0);
    b.amount[k] = look.crinkle_floor + (1 - look.crinkle_floor) * x * x * (3 - 2 * x);
  }
  return b;
}

std::map<std::pair<int, int>, double> film_fold_edges(
    const std::vector<Eigen::Vector3d>& p_W, const std::vector<std::array<int, 3>>& triangles,
    const FilmLook& look) {
  std::map<std::pair<int, int>, std::vector<Eigen::Vector3d>> normals;
  for (const auto& g : triangles) {
    for (int k : g)
      if (k < 0 || static_cast<std::size_t>(k) >= p_W.size())
        throw InputError("film_fold_edges: node " + std::to_string(k) + " is not in the film");
    const Eigen::Vector3d n = (p_W[g[1]] - p_W[g[0]]).cross(p_W[g[2]] - p_W[g[0]]);
    if (n.norm() < 1e-12) continue;
    for (int k = 0; k < 3; ++k)
      normals[std::minmax(g[(k + 1) % 3], g[(k + 2) % 3])].push_back(n.normalized());
  }
  std::map<std::pair<int, int>, double> out;
  for (const auto& [edge, n] : normals) {
    if (n.size() != 2) continue;
    const double angle = std::acos(std::clamp(n[0].dot(n[1]), -1.0, 1.0));
    const double x = std::clamp(angle / look.fold_line_full_rad, 0.0, 1.0);
    out[edge] = x * x * (3 - 2 * x);
  }
  return out;
}

void FilmLook::validate() const {
  auto bad = [](const std::string& field) {
    throw ConfigError("FilmLook." + field + " is out of range");
  };
  if (!(haze >= 0 && haze <= 1)) bad("haze");
  if (!(haze_crinkle >= 0 && haze_crinkle <= 2)) bad("haze_crinkle");
  if (!(zip_haze >= 0 && zip_haze <= 1)) bad("zip_haze");
  if (!(zip_width_m >= 0 && zip_inset_m >= 0)) bad("zip_width_m / zip_inset_m");
  if (!(zip_edge_m >= 0 && zip_edge_m <= 0.05)) bad("zip_edge_m");
  if (!(crinkle_gain_m >= 0 && crinkle_gain_m < 0.1)) bad("crinkle_gain_m");
  if (!(crinkle_scale >= 0.25 && crinkle_scale <= 8)) bad("crinkle_scale");
  if (!(reflection >= 0 && specular >= 0)) bad("reflection / specular");
  if (!(noise_sigma >= 0 && noise_sigma < 1)) bad("noise_sigma");
  if (!(mat_red_sd >= 0 && mat_red_sd < 0.4)) bad("mat_red_sd");
  if (!(noise_chroma_sigma >= 0 && noise_chroma_sigma < 1)) bad("noise_chroma_sigma");
  if (!(mat_sheen >= 0 && mat_sheen < 1)) bad("mat_sheen");
  if (!(rim_width_m >= 0 && rim_width_m < 0.05)) bad("rim_width_m");
  if (long_creases < 0 || medium_creases < 0) bad("long_creases / medium_creases");
  if (!(crinkle_floor >= 0 && crinkle_floor <= 1)) bad("crinkle_floor");
  if (!(bend_full_rad > 0 && bend_full_rad <= M_PI)) bad("bend_full_rad");
  if (!(fold_shade >= 0 && fold_shade < 1)) bad("fold_shade");
  if (!(ball_taut_m >= 0 && ball_taut_m <= 0.1)) bad("ball_taut_m");
  if (!(fold_line_dark >= 0 && fold_line_dark < 1)) bad("fold_line_dark");
  if (!(fold_line_width_m > 0 && fold_line_width_m <= 0.05)) bad("fold_line_width_m");
  if (!(fold_line_full_rad > 0 && fold_line_full_rad <= M_PI)) bad("fold_line_full_rad");
  if (!(shininess_min >= 1 && shininess_max >= shininess_min && shininess_max <= 2000))
    bad("shininess_min / shininess_max");
  if (!(blur_sigma_px >= 0 && blur_sigma_px <= 10)) bad("blur_sigma_px");
  if (!(smooth_normals == 0 || smooth_normals == 1)) bad("smooth_normals");
  if (!(mat_shading >= 0 && mat_shading < 0.5)) bad("mat_shading");
  if (!(haze_variation >= 0 && haze_variation <= 1)) bad("haze_variation");
  if (!(noise_chroma_yuv == 0 || noise_chroma_yuv == 1)) bad("noise_chroma_yuv");
  if (!(haze_wavelength_m >= 0.005 && haze_wavelength_m <= 1)) bad("haze_wavelength_m");
  if (!(ball_emission >= 0 && ball_emission <= 1 && ball_specular >= 0 && ball_specular <= 1))
    bad("ball_emission / ball_specular");
  if (!(mat_shading_wavelength_m >= 0.005 && mat_shading_wavelength_m <= 1))
    bad("mat_shading_wavelength_m");
  if (!(crease_half_width_m > 0 && std::isfinite(crease_amplitude)))
    bad("crease_half_width_m / crease_amplitude");
  for (int c = 0; c < 3; ++c)
    if (!(tint_bgr[c] >= 0 && tint_bgr[c] <= 1 && zip_tint_bgr[c] >= 0 && zip_tint_bgr[c] <= 1))
      bad("tint_bgr / zip_tint_bgr");
  for (int c = 0; c < 3; ++c)
    if (!(ball_bgr[c] >= 0 && ball_bgr[c] <= 1)) bad("ball_bgr");
  for (int c = 0; c < 3; ++c)
    if (!(white_level_bgr[c] > 0 && white_level_bgr[c] <= 1)) bad("white_level_bgr");
  if (!(key_light_pos_m.allFinite() && key_light_pos_m.z() > 0 && key_light_pos_m.norm() < 10))
    bad("key_light_pos_m");
  if (!(key_light_dir.allFinite() && key_light_dir.norm() > 1e-6)) bad("key_light_dir");
  if (!(key_light_shadow >= 0 && key_light_shadow <= 1)) bad("key_light_shadow");
}

namespace {

double look_number(const std::string& name, const std::string& text) {
  const auto x = parse_finite_number(text);
  if (!x) throw InputError("look override '" + name + "': '" + text + "' is not a number");
  return *x;
}
void set_look_field(double& field, const std::string& name, const std::string& text) {
  field = look_number(name, text);
}
void set_look_field(int& field, const std::string& name, const std::string& text) {
  const double x = look_number(name, text);
  if (x != std::floor(x) || std::abs(x) > 1e6)
    throw InputError("look override '" + name + "': not a whole number");
  field = static_cast<int>(x);
}
void set_look_field(Eigen::Vector3d& field, const std::string& name, const std::string& text) {
  std::stringstream parts(text);
  std::vector<std::string> items;
  for (std::string part; std::getline(parts, part, '/');) items.push_back(part);
  if (items.size() != 3)
    throw InputError("look override '" + name +
                     "': expected a/b/c (b/g/r for a colour, x/y/z for a position or direction)");
  Eigen::Vector3d c;
  for (int ch = 0; ch < 3; ++ch) c[ch] = look_number(name, items[ch]);
  field = c;
}

// Sets the fields named in spec (with_look_overrides' form) without validating the result.
void apply_look_overrides(FilmLook& look, const std::string& spec) {
  std::stringstream items(spec);
  std::string item;
  while (std::getline(items, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw InputError("look override '" + item + "': expected name=value");
    const std::string name = item.substr(0, eq), value = item.substr(eq + 1);
    bool known = false;
#define CLEARBAG_LOOK_SET_FIELD(f)       \
  if (!known && name == #f) {            \
    set_look_field(look.f, name, value); \
    known = true;                        \
  }
    CLEARBAG_FILM_LOOK_FIELDS(CLEARBAG_LOOK_SET_FIELD)
#undef CLEARBAG_LOOK_SET_FIELD
    if (!known) throw InputError("look override: unknown FilmLook field '" + name + "'");
  }
}

}  // namespace

FilmLook with_look_overrides(FilmLook look, const std::string& spec) {
  apply_look_overrides(look, spec);
  look.validate();
  return look;
}

FilmLook film_look_from_file(FilmLook look, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("film look file '" + path + "': cannot be read");
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::string item;  // the line without white space: "name=value"
    for (char ch : line)
      if (!std::isspace(static_cast<unsigned char>(ch))) item += ch;
    if (item.empty()) continue;
    const std::string where = "film look file '" + path + "' line " + std::to_string(number);
    if (item.find(',') != std::string::npos || item.find('=') == std::string::npos)
      throw InputError(where + ": expected one 'name = value'");
    try {
      apply_look_overrides(look, item);
    } catch (const InputError& e) {
      throw InputError(where + ": " + e.what());
    }
  }
  try {
    look.validate();
  } catch (const ConfigError& e) {
    throw ConfigError("film look file '" + path + "': " + e.what());
  }
  return look;
}

}  // namespace clearbag::sim
