#pragma once
/// How the simulated film, mat, ball and camera look (the renderer's appearance parameters), its
/// forms as text (command-line overrides, a look file) and the film's bend field. Appearance only:
/// the physics never reads it, and the settled-state cache keys do not include it.

#include <Eigen/Core>
#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace clearbag::sim {

/// How the film is shaded (see docs/sim.md, "Rendering"). Colours are BGR in [0, 1].
struct FilmLook {
  double haze = 0.40;  ///< milkiness at normal incidence (grows toward grazing angles) [-]
  /// Where the film bends (FilmBendField), its haze varies with the crinkle by this share of
  /// itself [-] (docs/design/film_texture.md).
  double haze_crinkle = 1.5;
  /// Colour of the haze (pink-grey: the room's light scattered by the film) [-]. The recordings'
  /// film pixels (colour rule, `lab realism --regions`) average BGR 181/179/188, min channel
  /// p10/p50/p90 122/171/240, 0.166 of them >= 220; with this tint the sim's on the recorded
  /// 25 x 27 cm bag are 189/190/195, 146/175/244, 0.186 (0.80/0.77/0.92 gives 210/209/211,
  /// 161/200/253, 0.305; docs/sim.md "Rendering").
  Eigen::Vector3d tint_bgr{0.66, 0.64, 0.80};
  /// The pink zip strip's colour [-] and its opacity, at least `zip_haze` [-]: the recordings'
  /// strip pixels (H > 150, S > 110 at 64x36) average BGR 135/95/211 and are 1.2 % of all pixels;
  /// with a 0.55 mix of 0.55/0.35/0.92 the sim's pinkest were 173/141/225, 0.4 % (the mat showed
  /// through). With 0.42/0.23/0.82 the strip pixels average 134/94/216 (real 139/97/215;
  /// 0.50/0.30/0.92 gives 151/108/236).
  Eigen::Vector3d zip_tint_bgr{0.42, 0.23, 0.82};
  double zip_haze = 0.5;
  double zip_inset_m = 0.015;  ///< zip strip centre, in from the +y edge of the film [m]
  double zip_width_m = 0.008;  ///< zip strip width [m]
  /// Outside each border the strip fades smoothly (smoothstep) to the film over this width: the
  /// strip is a moulded ridge, not a printed line (0: a sharp border) [m].
  double zip_edge_m = 0.004;
  double crinkle_gain_m = 0.006;  ///< normal tilt per unit of crinkle gradient [m]
  /// The crinkle's wavelengths (20/10/5/2.5 mm ridged noise octaves) times this [-]: 2.5 puts
  /// the finest octave at about one 64x36 pixel (docs/design/film_texture.md).
  double crinkle_scale = 2.5;
  double reflection = 0.5;  ///< brightness of the reflected surroundings (Fresnel) [-]
  double specular = 0.45;   ///< strength of the point lights' highlights [-]
  /// The mat's red over green changes from frame to frame by this relative deviation (normal,
  /// clamped to +-2.5 sd): in the recordings the mat's per-frame mean saturation has an sd of 18
  /// (red 55 +- 11 of 255, green 137 +- 7; sim before: 0.5) [-].
  double mat_red_sd = 0.17;
  /// Grey sheen of the mat, times (1 - cos) of the view angle from vertical less that at the image
  /// centre (the mean colour stays) [-]: in the
  /// recordings the mat's saturation rises from 147 in the top sixth of the crop to 159 in the
  /// bottom sixth while its value falls from 142 to 129 (sim before: flat 157, value rising).
  double mat_sheen = 0.26;
  /// The mat is a cloth with gentle undulations: its brightness varies by about this share
  /// (smooth noise, two octaves) [-] ...
  double mat_shading = 0.2;
  /// ... over this wavelength on the table [m].
  double mat_shading_wavelength_m = 0.08;
  /// Toward the film's outer edge the haze fades over this width to 0.35 of its value: the flat
  /// flange outside the seal is clearer; in the recordings 11 % of the mat-coloured pixels near
  /// the bag are desaturated (S < 128; sim 1.8 % without the fade, 2.3 % with it) [m].
  double rim_width_m = 0.012;
  /// Camera noise per pixel at full resolution, in luma (the same in all channels) [-] ...
  double noise_sigma = 0.019;
  /// ... plus chroma noise of this sigma in Cb and Cr (BT.601: it leaves the grey level unchanged;
  /// one value per pixel pair along a row, as in the YUYV colour stream) [-].
  double noise_chroma_sigma = 0.015;
  /// 1: the chroma noise in Cb/Cr as above; 0: independent per BGR channel instead [-].
  double noise_chroma_yuv = 1;
  /// The colour sensor's clipping level per channel, after white balance (BGR, in (0, 1]): a
  /// brighter pixel reads exactly this, without noise, as a saturated pixel of a real sensor does.
  /// Measured on the recordings: their pixels with all channels >= 245 (6.6 % of all) have the
  /// median BGR 251/255/254, blue clipping lowest (their hue sits at 36-42 of 180, yellow-green
  /// grey, where the sim's clipped whites were neutral grey at hue 0: the largest single
  /// mismatch of the HSV histograms, docs/design/default_bag.md). 1/1/1 = neutral [-].
  Eigen::Vector3d white_level_bgr{251.0 / 255, 1.0, 254.0 / 255};
  /// The ball's colour in the rendered scene (the MJCF's material is 1/0.42/0.15 RGB, emission 0.4;
  /// set here, so that it does not change the model and the settled-state cache keys) [-].
  /// The real ball pixels (through the film, 64x36) average BGR 94/131/230, the sim's
  /// with the MJCF's colour 103/167/241 (too yellow: hue 14 vs 8); with green 0.30: 98/133/234,
  /// but then the sim ball sits at the planners' lower ball hue bound (9) and the classical
  /// planner's ball landed 21 px off on flat seed 1 (SimRenderer.ClassicalPlanner...): kept at
  /// the MJCF's colour.
  Eigen::Vector3d ball_bgr{0.15, 0.42, 1.0};
  /// The ball's emission and specular coefficients in the rendered scene (MuJoCo's material terms;
  /// the MJCF's are 0.4 and 0.3) [-]: less emission shades the ball more from its lit to its dark
  /// side, as the real ball under the film is.
  double ball_emission = 0.2;
  double ball_specular = 0.1;
  /// The key light (the one that casts shadows) in the rendered scene: its position in the world
  /// frame [m] and the direction it points (x/y/z in the world frame, any length > 0) [-]. It
  /// stands on the far side of the table from the camera: in every recording the ball's upper half
  /// is 38-48 grey levels brighter than its lower half, and the film just below the ball darker
  /// than just above it (`scripts/ball_shading.py`); the MJCF's light (0.8/-0.2/1.6, pointing
  /// -0.2/0.2/-1), on the camera's side, gives 16 and the reverse. Set here, so that it changes
  /// neither the model nor the settled-state cache keys.
  Eigen::Vector3d key_light_pos_m{0.55, 0.8, 1.6};
  Eigen::Vector3d key_light_dir{0.0, -0.714, -1.628};
  /// The ball's shadow on the film: where the ball stands between a point of the film and the key
  /// light (a soft edge from 0.75 to 1.25 ball radii off the ray), the light the film scatters (its
  /// haze) loses this share, the key light's part of it (0: no shadow on the film) [-].
  double key_light_shadow = 0.6;
  int long_creases = 80;                ///< sharp straight creases 4-12 cm long, per layer
  int medium_creases = 120;             ///< ... and 1.5-4 cm long
  double crease_half_width_m = 0.0025;  ///< half-width of a crease's ridge [m]
  double crease_amplitude = 0.6;  ///< crease height in crinkle units (the noise spans [-1, 1]) [-]
  /// The haze varies smoothly over the bag by this share of itself, flat film included (smooth
  /// value noise in the bag's coordinates: the film thicker or thinner, more or less milky) [-] ...
  double haze_variation = 0.9;
  /// ... over this wavelength [m].
  double haze_wavelength_m = 0.03;
  /// The crinkle follows the film's geometry: its share of the full crinkle (normal tilt and haze
  /// variation) is this on flat film [-] ...
  double crinkle_floor = 0.05;
  /// ... rising smoothly to 1 where an adjacent triangle's normal turns this far from the film's
  /// smooth normal at a particle [rad].
  double bend_full_rad = 1.6;
  /// Where the film bends it is darker by up to this share of its brightness (light trapped in
  /// the fold), scaled by the bend share above crinkle_floor [-].
  double fold_shade = 0.0;
  /// Fold lines: along each edge of the simulated film's triangle grid the film is darker by up
  /// to this share, scaled by how far the two triangles there turn from each other (smoothstep to
  /// full at fold_line_full_rad), over a Gaussian profile of half-width fold_line_width_m across
  /// the edge: the folds and creases of the simulated film's own shape, as lines (0: off) [-].
  double fold_line_dark = 0.5;
  double fold_line_width_m = 0.008;  ///< [m]
  double fold_line_full_rad = 0.8;   ///< [rad]
  /// Film stretched over the ball is taut: at each point of the film within this distance of the
  /// ball's surface the crinkle share and the fold lines fall linearly, to 0 on the surface [m].
  double ball_taut_m = 0.03;
  /// The point lights' Blinn-Phong exponent, drawn per frame between these [-].
  double shininess_min = 30;
  double shininess_max = 280;
  /// The lens blur, a Gaussian of this sigma at full resolution [px].
  double blur_sigma_px = 0.8;
  /// 1: the film shaded with its smooth normals (interpolated over each triangle); 0: with each
  /// triangle's own flat normal [-].
  double smooth_normals = 1;
  /// Throws ConfigError naming the first field out of range.
  void validate() const;
};

/// `look` with fields set from "name=value,name=value" (a colour as "b/g/r", a position or a
/// direction as "x/y/z"; the names are FilmLook's fields), for trying looks from the command line
/// (`clearbag lab realism --look`).
/// Throws InputError naming an unknown field or a malformed value, ConfigError (validate()) for
/// one out of range.
FilmLook with_look_overrides(FilmLook look, const std::string& spec);

/// A look's file form: one `name = value` per line over `look` (the names and value forms of
/// with_look_overrides; `#` starts a comment; blank lines are skipped), validated. Throws
/// InputError naming the file, the line and the field for an unknown field, a malformed line or
/// value, or a file that cannot be read; ConfigError (validate()) for a value out of range.
FilmLook film_look_from_file(FilmLook look, const std::string& path);

/// The triangles of an nx x ny grid of nodes (row-major, index j * nx + i), square by square (j,
/// then i), each square split along its (i, j)-(i+1, j+1) diagonal into (i, j)-(i+1, j)-(i+1, j+1)
/// and (i, j)-(i+1, j+1)-(i, j+1): the one triangulation of the film that the bend field, the fold
/// lines and the renderer share. Empty for a grid smaller than 2 x 2.
std::vector<std::array<int, 3>> film_grid_triangles(int nx, int ny);

/// A film layer's own geometry, per grid node (index j * nx + i): the smooth normal (the
/// area-weighted mean of the adjacent triangles' normals, the winding of the grid) and the share of
/// the full crinkle the film carries there. Real film is smooth and clear where it lies flat and
/// crinkled where it bends: the share is FilmLook::crinkle_floor on flat film and rises smoothly
/// (smoothstep) to 1 where an adjacent triangle's normal turns FilmLook::bend_full_rad from the
/// node's.
struct FilmBendField {
  std::vector<Eigen::Vector3d> normal;
  std::vector<double> amount;
};
/// From the layer's positions p_W (nx * ny, row-major: j * nx + i). Throws InputError for a grid
/// smaller than 2 x 2 or a size mismatch.
FilmBendField film_bend_field(const std::vector<Eigen::Vector3d>& p_W, int nx, int ny,
                              const FilmLook& look);

/// The fold-line strength of each edge that two triangles share, keyed by the edge's node indices
/// into p_W (smaller first): smoothstep of the angle between the two triangles' normals (by their
/// winding) over FilmLook::fold_line_full_rad, in [0, 1]. Edges of one triangle only, or of more
/// than two, and degenerate triangles are left out. The renderer passes both film layers, whose
/// seal ring shares its nodes, so the seal's edges carry the angle at which the layers meet there.
/// Throws InputError for a node index outside p_W.
std::map<std::pair<int, int>, double> film_fold_edges(
    const std::vector<Eigen::Vector3d>& p_W, const std::vector<std::array<int, 3>>& triangles,
    const FilmLook& look);

// clang-format off
/// Every FilmLook field, for its JSON form (sim_config_json.hpp) and its text form (overrides,
/// look files): one list, so a new field is read and written everywhere.
#define CLEARBAG_FILM_LOOK_FIELDS(X) \
  X(haze) X(haze_crinkle) X(tint_bgr) X(zip_tint_bgr) X(zip_haze) X(zip_inset_m) X(zip_width_m) \
  X(zip_edge_m) X(crinkle_gain_m) X(crinkle_scale) X(reflection) X(specular) X(mat_red_sd) \
  X(mat_sheen) X(mat_shading) X(mat_shading_wavelength_m) X(rim_width_m) X(noise_sigma) \
  X(noise_chroma_sigma) X(noise_chroma_yuv) X(white_level_bgr) X(ball_bgr) X(ball_emission) \
  X(ball_specular) X(key_light_pos_m) X(key_light_dir) X(key_light_shadow) X(long_creases) \
  X(medium_creases) X(crease_half_width_m) X(crease_amplitude) X(haze_variation) \
  X(haze_wavelength_m) X(crinkle_floor) X(bend_full_rad) X(fold_shade) \
  X(fold_line_dark) X(fold_line_width_m) X(fold_line_full_rad) X(ball_taut_m) X(shininess_min) \
  X(shininess_max) X(blur_sigma_px) X(smooth_normals)
// clang-format on

}  // namespace clearbag::sim
