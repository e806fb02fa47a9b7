#include "ripples/config/threshold_file.hpp"

#include <cmath>

#include <fmt/format.h>

#include "ripples/config/config.hpp"
#include "ripples/config/toml_file.hpp"

namespace ripples {

real read_threshold(const std::string& path, real density_ratio, real reynolds) {
  const std::string context = fmt::format("wind.threshold_file = \"{}\": ", path);
  const toml::table t = parse_toml(read_text_file(path, context), context + path);
  const auto s = t["density_ratio"].value<double>(), R = t["reynolds"].value<double>();
  const toml::array* u = t["u_threshold"].as_array();
  if (!s || !R || !u || u->size() != 2 || !(*u)[0].value<double>())
    throw ConfigError(fmt::format(
        "wind.threshold_file = \"{}\": not a threshold file (needs density_ratio, reynolds, u_threshold = [value, "
        "error]; `ripples threshold` writes one)", path));
  auto differs = [](double a, double b) { return std::fabs(a - b) > 1e-9 * std::fabs(b); };
  if (differs(*s, density_ratio) || differs(*R, reynolds))
    throw ConfigError(fmt::format(
        "wind.threshold_file = \"{}\": measured at density_ratio = {}, reynolds = {}, but this case has "
        "density_ratio = {}, reynolds = {}", path, *s, *R, density_ratio, reynolds));
  const double v = *(*u)[0].value<double>();
  if (!(v > 0)) throw ConfigError(fmt::format("wind.threshold_file = \"{}\": u_threshold = {} is not > 0", path, v));
  return v;
}

}  // namespace ripples
