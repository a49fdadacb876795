// The grid of `clearbag lab fit`: parameters, values, folders.
#include "sim/fit_grid.hpp"

#include <cmath>
#include <sstream>

#include "clearbag/core/errors.hpp"
#include "number_list.hpp"

namespace clearbag::cli {

namespace {

/// A parameter the fit can vary: its range (that of the sweep's option) and where it lies in the
/// sweep's config.json.
struct FitParameter {
  const char* name;
  double low, high;
  /// The keys of config.json that record the value in effect (the second one, if any, for the
  /// tape share, which sets the fold's and the seal's share together).
  const char* config_keys[2];
};

// h-min-scale is recorded as the scale; the shares and the damping as the values themselves.
// tape-share is the one share of the squeeze that every film carries between tape pads
// (docs/design/seal_share.md: tape has no second free number), fold and seal alike.
constexpr FitParameter kParameters[] = {
    {"tape-share", 0.0, 1.0, {"tape_fold_force_share", "tape_seal_force_share"}},
    {"tape-fold-share", 0.0, 1.0, {"tape_fold_force_share", nullptr}},
    {"tape-seal-share", 0.0, 1.0, {"tape_seal_force_share", nullptr}},
    {"h-min-scale", 0.05, 10.0, {"h_min_scale", nullptr}},
    {"film-damping", 1e-6, 0.01, {"film_damping_n_s_m", nullptr}},
};

const FitParameter& parameter(const std::string& name, const std::string& where) {
  for (const auto& p : kParameters)
    if (name == p.name) return p;
  throw InputError(where + ": unknown parameter '" + name +
                   "' (tape-share, tape-fold-share, tape-seal-share, h-min-scale or "
                   "film-damping)");
}

/// Whether two parameters set a common config.json key (tape-share and either tape share).
bool set_a_common_key(const FitParameter& a, const FitParameter& b) {
  for (const char* x : a.config_keys)
    for (const char* y : b.config_keys)
      if (x != nullptr && y != nullptr && std::string(x) == y) return true;
  return false;
}

std::string format_value(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

FitAxis parse_fit_axis(const std::string& spec) {
  const std::string where = "--grid " + spec;
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
    throw InputError(where + ": expected NAME=v1,v2,... (e.g. tape-fold-share=0.015,0.0175)");
  FitAxis axis;
  axis.name = spec.substr(0, eq);
  const auto& p = parameter(axis.name, where);
  for (const double v : parse_numbers(where, spec.substr(eq + 1))) {
    const std::string item = format_value(v);
    if (v < p.low || v > p.high)
      throw InputError(where + ": " + item + " is out of [" + format_value(p.low) + ", " +
                       format_value(p.high) + "]");
    for (double w : axis.values)
      if (w == v) throw InputError(where + ": " + item + " is given twice");
    axis.values.push_back(v);
  }
  if (axis.values.empty()) throw InputError(where + ": no values");
  return axis;
}

std::vector<FitPointSpec> expand_fit_grid(const std::vector<FitAxis>& axes) {
  if (axes.empty()) throw InputError("--grid: at least one parameter is needed");
  for (std::size_t i = 0; i < axes.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (axes[i].name == axes[j].name)
        throw InputError("--grid: " + axes[i].name + " is given twice");
      else if (set_a_common_key(parameter(axes[i].name, "--grid"),
                                parameter(axes[j].name, "--grid")))
        throw InputError("--grid: " + axes[j].name + " and " + axes[i].name +
                         " both set a tape share");
  std::vector<FitPointSpec> points{{}};
  for (const auto& axis : axes) {
    std::vector<FitPointSpec> next;
    for (const auto& p : points)
      for (double v : axis.values) {
        FitPointSpec q = p;
        q.values.push_back(v);
        q.folder += (q.folder.empty() ? "" : "__") + axis.name + "_" + format_value(v);
        next.push_back(q);
      }
    points = std::move(next);
  }
  return points;
}

void apply_fit_point(const std::vector<FitAxis>& axes, const FitPointSpec& point,
                     WorldOptions& world) {
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const double v = point.values.at(i);
    if (axes[i].name == "tape-share") {
      world.tape_fold_share = v;
      world.tape_seal_share = v;
    } else if (axes[i].name == "tape-fold-share")
      world.tape_fold_share = v;
    else if (axes[i].name == "tape-seal-share")
      world.tape_seal_share = v;
    else if (axes[i].name == "h-min-scale")
      world.h_min_scale = v;
    else if (axes[i].name == "film-damping")
      world.film_damping_n_s_m = v;
    else
      parameter(axes[i].name, "--grid");  // throws
  }
}

void check_point_config(const std::vector<FitAxis>& axes, const FitPointSpec& point,
                        const nlohmann::json& config, const std::string& folder) {
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const auto& p = parameter(axes[i].name, "--grid");
    const double want = point.values.at(i);
    for (const char* key : p.config_keys) {
      if (key == nullptr) continue;
      if (!config.contains(key) || !config.at(key).is_number())
        throw InputError(folder + "/config.json: no " + key);
      const double got = config.at(key).get<double>();
      if (std::abs(got - want) > 1e-9 * std::max(1.0, std::abs(want)))
        throw InputError(folder + "/config.json: " + key + " = " + format_value(got) +
                         ", the grid point has " + axes[i].name + " " + format_value(want));
    }
  }
}

}  // namespace clearbag::cli
