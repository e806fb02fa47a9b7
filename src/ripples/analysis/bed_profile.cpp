#include "ripples/analysis/bed_profile.hpp"

#include <algorithm>
#include <cmath>

namespace ripples {

Profile volume_fraction_profile(const Grains& g, real lx, real dz, real zmax, bool include_fixed) {
  Profile p;
  p.dz = dz;
  p.phi.assign(static_cast<std::size_t>(std::ceil(zmax / dz)), 0);
  accumulate_volume_fraction(g, lx, dz, include_fixed, [&](std::size_t i) { return g.z[i]; }, p.phi);
  return p;
}

BedMeasure measure_bed(const Profile& prof, real z_lo, real margin) {
  BedMeasure m;
  const std::size_t n = prof.phi.size();
  auto bin = [&](real z) { return std::min(n, static_cast<std::size_t>(std::max<real>(z, 0) / prof.dz)); };
  // First guess of the surface: the highest bin above half the maximum.
  const real peak = *std::max_element(prof.phi.begin(), prof.phi.end());
  std::size_t top = bin(z_lo);
  for (std::size_t k = bin(z_lo); k < n; ++k)
    if (prof.phi[k] > 0.5 * peak) top = k;
  const real guess = prof.z_centre(top);
  // phi_b: mean over the bulk, away from the floor and the surface.
  real sum = 0;
  std::size_t cnt = 0;
  for (std::size_t k = bin(z_lo); k < bin(guess - margin); ++k) {
    sum += prof.phi[k];
    ++cnt;
  }
  m.phi_b = cnt ? sum / static_cast<real>(cnt) : peak;
  // Surface: first crossing of phi_b/2 from above, scanning up from the bulk.
  const real half = 0.5 * m.phi_b;
  m.surface = guess;
  for (std::size_t k = bin(guess - margin); k + 1 < n; ++k) {
    if (prof.phi[k] >= half && prof.phi[k + 1] < half) {
      const real f = (prof.phi[k] - half) / (prof.phi[k] - prof.phi[k + 1]);
      m.surface = prof.z_centre(k) + f * prof.dz;
      break;
    }
  }
  return m;
}

real grain_volume(const Grains& g, bool include_fixed) {
  real v = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (include_fixed || !g.fixed[i]) v += real(M_PI) / 6 * std::pow(2 * g.radius[i], 3);
  return v;
}

}  // namespace ripples
