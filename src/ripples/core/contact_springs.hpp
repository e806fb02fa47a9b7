// The tangential springs of the contacts (the contact history), by grain id rather than array
// index, so that they survive a save, a load and a re-ordering of the grains.
#pragma once

#include <cstdint>
#include <vector>

#include "ripples/core/real.hpp"

namespace ripples {

struct ContactSprings {
  // Grain-grain contacts: the spring elongation between grains id_a[k] and id_b[k] (either order:
  // the scalar spring is symmetric in the two grains).
  std::vector<std::uint64_t> id_a, id_b;
  std::vector<real> spring;
  // Contacts with the flat floor wall.
  std::vector<std::uint64_t> wall_id;
  std::vector<real> wall_spring;

  bool empty() const { return spring.empty() && wall_spring.empty(); }
};

}  // namespace ripples
