#pragma once
/// The grid of `clearbag lab fit`: which world parameters it varies, their values, and the sweep
/// folder of each grid point.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/sim_cli.hpp"

namespace clearbag::cli {

/// One varied parameter: its option name (as on `clearbag sim sweep`) and its values.
struct FitAxis {
  /// tape-share (the fold's and the seal's share together), tape-fold-share, tape-seal-share,
  /// h-min-scale or film-damping
  std::string name;
  std::vector<double> values;
};

/// "NAME=v1,v2,..." -> FitAxis; InputError naming the spec for an unknown name, a value that does
/// not parse, one out of the option's range, or a repeated value.
FitAxis parse_fit_axis(const std::string& spec);

/// One grid point: a value per axis and its sweep folder's name (e.g.
/// "tape-fold-share_0.0175__h-min-scale_1").
struct FitPointSpec {
  std::vector<double> values;
  std::string folder;
};

/// Every combination of the axes' values, the first axis varying slowest. InputError for no axis,
/// an axis repeated, or tape-share beside another tape share.
std::vector<FitPointSpec> expand_fit_grid(const std::vector<FitAxis>& axes);

/// Sets a grid point's values on the world options the sweep runs with.
void apply_fit_point(const std::vector<FitAxis>& axes, const FitPointSpec& point,
                     WorldOptions& world);

/// Whether a sweep folder's config.json (as `clearbag sim sweep` writes it) holds the point's
/// values; InputError naming the folder and the parameter where it does not.
void check_point_config(const std::vector<FitAxis>& axes, const FitPointSpec& point,
                        const nlohmann::json& config, const std::string& folder);

}  // namespace clearbag::cli
