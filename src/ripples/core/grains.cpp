#include "ripples/core/grains.hpp"

namespace ripples {

void Grains::set_free_masses(std::size_t i) {
  const real dia = 2 * radius[i];  // (exactly the diameter add() was given: dia / 2 * 2)
  const real m = dia * dia * dia;
  inv_mass[i] = 1 / m;
  inv_inertia[i] = 1 / (m * dia * dia / 10);
}

void Grains::add(real dia, real x0, real z0, real vx0, real vz0, real omega0, bool is_fixed) {
  x.push_back(x0);
  z.push_back(z0);
  vx.push_back(is_fixed ? 0 : vx0);
  vz.push_back(is_fixed ? 0 : vz0);
  omega.push_back(is_fixed ? 0 : omega0);
  fx.push_back(0);
  fz.push_back(0);
  torque.push_back(0);
  radius.push_back(dia / 2);
  inv_mass.push_back(0);
  inv_inertia.push_back(0);
  fixed.push_back(is_fixed ? 1 : 0);
  id.push_back(id.size());
  if (!is_fixed) set_free_masses(size() - 1);
}

void Grains::reserve(std::size_t n) {
  for (auto* v : {&x, &z, &vx, &vz, &omega, &fx, &fz, &torque, &radius, &inv_mass, &inv_inertia})
    v->reserve(n);
  fixed.reserve(n);
  id.reserve(n);
}

void Grains::clear() {
  for (auto* v : {&x, &z, &vx, &vz, &omega, &fx, &fz, &torque, &radius, &inv_mass, &inv_inertia})
    v->clear();
  fixed.clear();
  id.clear();
  ghosts = 0;
}

real Grains::mass(std::size_t i) const {
  const real dia = 2 * radius[i];
  return dia * dia * dia;
}

void Grains::reorder(std::span<const std::uint32_t> order, Scratch& scratch) {
  for (auto* v : {&x, &z, &vx, &vz, &omega, &fx, &fz, &torque, &radius, &inv_mass, &inv_inertia})
    permute(*v, order, scratch.r);
  permute(fixed, order, scratch.u8);
  permute(id, order, scratch.u64);
}

std::size_t Grains::count_free() const {
  std::size_t n = 0;
  for (auto f : fixed) n += (f == 0);
  return n;
}

}  // namespace ripples
