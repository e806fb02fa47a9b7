// The slab decomposition against the serial engine: run under `mpirun -np N` (tests/CMakeLists.txt
// registers N = 1..4). Every rank steps the same small case twice more on its own, serially, as
// the reference; the decomposed run must follow it to round-off.
//
// "To round-off" is measured, not assumed: the decomposition adds the loads of a grain in another
// order than the serial run does, and so does the serial run with its grains handed over in the
// reverse order (and not re-sorted). That second serial run is the yardstick: over the same
// horizon the decomposed run may differ from the serial one by at most kRoundOffFactor times as
// much as the reversed serial run does. Both are last-bit perturbations grown by the same
// dynamics, so their ratio is of order one (1.5 when this test was written); a wrong ghost, a
// lost contact history or a missing load gives differences of order 1e-3 d or more within the
// horizon. On one rank there is no domain: the run is the serial one bit for bit.
//
// The case: a rough floor and 480 grains of diameters 0.8-1.2 d dropped on it with a drift of
// 1.5 sqrt(g d) along x under a wind of u_* = 5 sqrt(g d) that the grains slow down: they cross
// slab faces and the periodic seam, collide, settle and are driven, with the wind's sums reduced
// over the ranks. Also checked: two decomposed runs are the same bit for bit, and the contacts and
// the collision log gathered over the ranks count each pair once, as the serial run does (exact
// counts: within the round-off horizon no contact is near enough its threshold to flip). With
// the argument "skins", the same with per-grain skins; with "rebalance", a block of grains (a
// quarter of the case's) drifting at 4.5 sqrt(g d) across the slabs and the seam, which are
// rebalanced at every neighbour rebuild at which the ranks' counts differ at all (tolerance 0):
// faces move under grains in contact again and again, and the counts must stay within 10 % of
// the mean, while a third run without rebalancing must end out of balance by more than 20 % (or
// the case did not test it).
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <mpi.h>

#include "mpi_case.hpp"
#include "ripples/engine/simulation.hpp"
#include "ripples/parallel/mpi_session.hpp"
#include "ripples/parallel/slab_domain.hpp"

using namespace ripples;
using namespace ripples::mpi_test;

namespace {

constexpr double kRoundOffFactor = 10;  // see above: the ratio is of order one
constexpr std::uint64_t kSteps = 4000;    // 2 sqrt(d/g): several hundred contacts per grain

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(argc, argv);
  const int rank = world_rank(), size = world_size();
  bool ok = true;
  auto fail = [&](const char* what, double value) {
    std::fprintf(stderr, "rank %d of %d: %s (%.3g)\n", rank, size, what, value);
    ok = false;
  };

  // "skins": per-grain skins (neighbor.skin_max = 1 d): the halo is the largest contact range
  // plus the largest skin. "rebalance": a block of grains drifting across the slabs.
  bool skins = false, rebalance = false;
  for (int a = 1; a < argc; ++a) skins |= std::string(argv[a]) == "skins", rebalance |= std::string(argv[a]) == "rebalance";
  Case forward = make_case(false, rebalance);
  Case reversed_case = make_case(true, rebalance);  // the yardstick keeps its reversed order: no re-sort
  for (Case* c : {&forward, &reversed_case})
    if (skins) c->params.skin_max = 1, c->params.skin_time = 0.05;
  forward.params.sort_every = 500;  // the reference and the decomposed runs re-sort, as long runs do
  Simulation serial = start(forward, nullptr);
  Simulation reversed = start(reversed_case, nullptr);
  auto domain = [&] {
    std::shared_ptr<Domain> d = make_domain();
    if (auto* slabs = dynamic_cast<SlabDomain*>(d.get()); slabs && rebalance) slabs->set_rebalance_tolerance(0);
    return d;
  };
  Simulation decomposed = start(forward, domain());
  Simulation again = start(forward, domain());
  std::shared_ptr<Domain> fixed_slabs = make_domain();
  if (auto* slabs = dynamic_cast<SlabDomain*>(fixed_slabs.get())) slabs->set_rebalance_tolerance(-1);
  std::optional<Simulation> unbalanced;
  if (rebalance && size > 1) unbalanced.emplace(start(forward, fixed_slabs));
  constexpr real kCollisionSpeed = 0.1;  // [sqrt(g d)]: the dropped grains' impacts
  serial.log_collisions(kCollisionSpeed);
  decomposed.log_collisions(kCollisionSpeed);
  for (std::uint64_t s = 0; s < kSteps; ++s) {
    serial.step();
    reversed.step();
    decomposed.step();
    again.step();
    if (unbalanced) unbalanced->step();
  }
  const Grains ref = by_id(serial.grains());
  const Grains rev = by_id(reversed.grains());
  const Grains dec = decomposed.domain() ? decomposed.domain()->gather(decomposed.grains()) : by_id(decomposed.grains());
  const Grains dec2 = again.domain() ? again.domain()->gather(again.grains()) : by_id(again.grains());
  if (dec.size() != ref.size()) fail("grains lost or duplicated: count", static_cast<double>(dec.size()));
  for (std::size_t i = 0; ok && i < dec.size(); ++i)
    if (dec.id[i] != i) fail("grain ids not 0..n-1 after the gather: id", static_cast<double>(dec.id[i]));
  if (!ok) abort_all(1);

  const double yardstick = largest_difference(ref, rev, forward.params.box.lx);
  const double diff = largest_difference(ref, dec, forward.params.box.lx);
  const double repeat = largest_difference(dec, dec2, forward.params.box.lx);
  const double allowed = kRoundOffFactor * yardstick;
  // The horizon must stay in the round-off regime, or the yardstick says nothing.
  if (yardstick > 1e-7) fail("the reversed serial run drifted beyond round-off: shorten the horizon", yardstick);
  if (!(diff <= allowed)) fail("the decomposed run left the serial one by more than round-off", diff);
  if (repeat != 0) fail("two decomposed runs differ", repeat);
  if (size == 1 && diff != 0) fail("one rank is not the serial run bit for bit", diff);
  std::size_t serial_collisions = 0;
  for (const auto& list : serial.collisions()) serial_collisions += list.size();
  const std::size_t collisions = decomposed.gathered_collisions().size();
  const ContactStats contacts = decomposed.gathered_contacts();
  if (rank == 0 && collisions != serial_collisions)
    fail("the collisions gathered over the ranks are not the serial run's: count", static_cast<double>(collisions));
  if (rank == 0 && serial_collisions < 100) fail("too few collisions logged to test the count", static_cast<double>(serial_collisions));
  if (rank == 0 && contacts.contacts != serial.last_contacts().contacts)
    fail("the contacts summed over the ranks are not the serial run's: count", static_cast<double>(contacts.contacts));
  const Energy e_ref = serial.energy(), e_dec = decomposed.energy();
  const double de = std::fabs(e_ref.total() - e_dec.total()) / std::fabs(e_ref.total());
  if (!(de < 1e-9)) fail("the energies differ (relative)", de);
  const real q_ref = serial.wind()->tau_f()[0], q_dec = decomposed.wind()->tau_f()[0];
  if (!(std::fabs(q_ref - q_dec) <= 1e-9 * std::fabs(q_ref))) fail("the fluid shear stress at the bed differs", q_dec - q_ref);

  // Grains must have crossed slab faces and, into rank 0 from rank N - 1 (the wind blows along
  // +x), the periodic seam, or the test did not test the migration.
  SlabDomain::Traffic traffic;
  if (auto* slabs = dynamic_cast<const SlabDomain*>(decomposed.domain())) traffic = slabs->traffic();
  if (size > 1 && traffic.from_left == 0)
    fail(rank == 0 ? "no grain crossed the periodic seam" : "no grain crossed a slab face", 0);
  if (size > 1 && rebalance && traffic.rebalances == 0) fail("the slabs were never rebalanced", 0);
  // The grains a rank owns at the end, against the mean: with rebalancing near 1 (the faces
  // follow the grains; what is left is the grains' motion since the last rebuild).
  auto most_owned = [&](const Simulation& sim) {
    unsigned long long owned = sim.grains().owned(), most = owned;
    if (size > 1) MPI_Allreduce(&owned, &most, 1, MPI_UNSIGNED_LONG_LONG, MPI_MAX, MPI_COMM_WORLD);
    return static_cast<double>(most) * size / static_cast<double>(dec.size());
  };
  const double imbalance = most_owned(decomposed);
  const double without = unbalanced ? most_owned(*unbalanced) : 1;
  if (size > 1 && rebalance && !(imbalance <= 1.1)) fail("rebalanced, a rank still owns too many grains (max / mean)", imbalance);
  if (unbalanced && !(without > 1.2)) fail("the case does not unbalance fixed slabs (max / mean)", without);
  int all_ok = ok ? 1 : 0;
  if (size > 1) MPI_Allreduce(MPI_IN_PLACE, &all_ok, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
  if (rank == 0)
    std::printf("%d ranks%s%s: %zu grains over %llu steps; largest difference from the serial run %.3g (reversed serial "
                "run %.3g, allowed %.3g); repeat %.3g; energy %.3g relative; %zu collisions, %zu contacts; rank 0: %llu grains in across the seam, %llu "
                "messages, %llu bytes, %llu rebalances; the most grains a rank owns %.3f times the mean (%.3f with fixed slabs)\n",
                size, skins ? " (per-grain skins)" : "", rebalance ? " (rebalanced)" : "", dec.size(), static_cast<unsigned long long>(kSteps), diff, yardstick, allowed, repeat, de, collisions, contacts.contacts,
                static_cast<unsigned long long>(traffic.from_left), static_cast<unsigned long long>(traffic.messages),
                static_cast<unsigned long long>(traffic.bytes), static_cast<unsigned long long>(traffic.rebalances), imbalance, without);
  return all_ok ? 0 : 1;
}
