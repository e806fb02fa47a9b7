// Physical settings of Table S1 of Duran, Claudin & Andreotti (PNAS 2014), and their conversion to
// the control parameters s = rho_p / rho_f and R = (d/nu) sqrt((s - 1) g d). The table gives
// ranges (d 165-185 um on Earth, 100-200 um and rho_f 1.5e-2 to 2.2e-2 kg/m^3 on Mars); the
// presets take the middle of each range. (The table prints the units of g and nu swapped; the
// values are right.)
#pragma once

#include <cmath>
#include <string_view>

#include "ripples/core/real.hpp"

namespace ripples {

struct PhysicalSetting {
  std::string_view name;
  real g;      // [m/s^2]
  real rho_f;  // [kg/m^3]
  real nu;     // [m^2/s]
  real d;      // [m]
  real rho_p;  // [kg/m^3]

  real density_ratio() const { return rho_p / rho_f; }
  real reynolds() const { return d / nu * std::sqrt((density_ratio() - 1) * g * d); }
  real length_unit() const { return d; }                        // d [m]
  real time_unit() const { return std::sqrt(d / g); }           // sqrt(d/g) [s]
  real velocity_unit() const { return std::sqrt(g * d); }       // sqrt(g d) [m/s]
};

inline constexpr PhysicalSetting kEarth{"earth", 9.8, 1.2, 1.5e-5, 175e-6, 2650};
inline constexpr PhysicalSetting kMars{"mars", 3.7, 1.85e-2, 6.3e-4, 150e-6, 3000};

}  // namespace ripples
