#include "ripples/dem/contacts.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ripples/core/box.hpp"
#include "ripples/core/clones.hpp"
#include "ripples/core/threads.hpp"

namespace ripples {

namespace {

struct Arrays {
  const std::uint32_t* __restrict start;
  const std::uint32_t* __restrict partner;
  const std::uint32_t* __restrict first;
  const real* __restrict x;
  const real* __restrict z;
  const real* __restrict vx;
  const real* __restrict vz;
  const real* __restrict w;
  const real* __restrict r;
  const real* __restrict im;  // inverse masses
  real* __restrict fx;
  real* __restrict fz;
  real* __restrict tq;
  real* __restrict hist;
  // Several ranks: a pair of grains that two ranks hold (an owned grain and a ghost, or two
  // ghosts) is computed wherever it is held, but counted (contacts, the collision log) only on
  // the rank that owns its grain of lower id, so that the counts add up over the ranks. One rank:
  // every grain is owned (owned = n) and every pair counts.
  const std::uint64_t* __restrict id;
  std::size_t rank_owned;
  bool all_count;  // no ghosts
  bool counts(std::size_t i, std::size_t j) const { return all_count || (id[i] < id[j] ? i : j) < rank_owned; }
};

Arrays arrays(Grains& g, const NeighborList& nl, std::vector<real>& history) {
  return {nl.start().data(), nl.partner().data(), nl.first().data(), g.x.data(), g.z.data(), g.vx.data(), g.vz.data(),
          g.omega.data(), g.radius.data(), g.inv_mass.data(), g.fx.data(), g.fz.data(), g.torque.data(), history.data(),
          g.id.data(), g.owned(), g.ghosts == 0};
}

// The contact of pair k = (i, j) (pair_interaction): advances its spring, adds -F to j and
// returns F on i in (fxk, fzk, tqk); false (and the spring reset) if the grains do not touch.
inline bool pair_force(const Arrays& a, std::uint32_t k, std::size_t i, std::uint32_t j, const ContactParams& p,
                       real lx, real dt, real& fxk, real& fzk, real& tqk, ContactStats& st,
                       std::vector<real>* collisions, real collision_speed) {
  const real dx = min_image(a.x[i] - a.x[j], lx);
  const real dz = a.z[i] - a.z[j];
  const real ri = a.r[i], rj = a.r[j];
  const PairInteraction f = pair_interaction(pair_contact(p, a.im[i], a.im[j]), dx, dz, ri, rj,
                                             a.vx[i] - a.vx[j], a.vz[i] - a.vz[j], a.w[i], a.w[j], a.hist[k], dt, true,
                                             collision_speed);
  if (!f.touch()) {
    a.hist[k] = 0;
    return false;
  }
  const bool counted = a.counts(i, j);
  if (collisions && f.collision() && counted) collisions->push_back(a.z[j] + dz * (rj / (ri + rj)));
  a.hist[k] = f.spring;
  fxk = f.fx;
  fzk = f.fz;
  tqk = f.torque_i;
  a.fx[j] -= fxk;
  a.fz[j] -= fzk;
  a.tq[j] += f.torque_j;
  st.contacts += counted;
  if (f.overlap > st.max_overlap) st.max_overlap = f.overlap;
  return true;
}

// The contact kernel in two passes over chunks of the list (docs/performance.md):
//   A. pair_chunk: every pair of the chunk at once, straight-line code the compiler vectorises
//      (gathers of the two grains' data, the law with selects instead of branches): the force on
//      i, the two torques, the new spring, whether it touches and whether a collision began;
//   B. pair_block: grain by grain, the loads added in the order of the list (i's sum, then -F on
//      each j), the set-aside pairs and the collision log, as the one-pass loop did.
// Both are pair_interaction (physics/pair_interaction.hpp: B calls it, A writes it out; no
// contraction into FMA: the file is built with -ffp-contract=off), so the loads are bit for bit
// those of the one-pass loop.
constexpr std::size_t kChunkPairs = 256;

struct ChunkOut {
  alignas(64) real fx[kChunkPairs];
  alignas(64) real fz[kChunkPairs];
  alignas(64) real ti[kChunkPairs];
  alignas(64) real tj[kChunkPairs];
  alignas(64) real cz[kChunkPairs];       // contact-point height (for the collision log)
  alignas(64) real overlap[kChunkPairs];
  alignas(64) std::uint32_t flag[kChunkPairs];  // bit 0: touches (partner owned); bit 1: a collision began
};

// Pairs k0 .. k0 + m of the list (m <= kChunkPairs; partners jj = partner + k0, springs hist =
// history + k0), their first grains in ii. A pair whose partner is at or beyond `owned` is left
// alone (its spring too): the serial pass does it.
// kScaled: each pair's damping from its grains' inverse masses im (pair_contact; contact.damping =
// "restitution"); otherwise p for every pair. The body is inlined (flatten) into two functions
// cloned for AVX-512 and AVX2 (core/clones.hpp), one for each.
template <bool kScaled>
inline void pair_chunk_body(
    std::size_t m, const std::uint32_t* __restrict ii, const std::uint32_t* __restrict jj, real* __restrict hist,
    const real* __restrict x, const real* __restrict z, const real* __restrict vx, const real* __restrict vz,
    const real* __restrict w, const real* __restrict r, const real* __restrict im, std::uint32_t owned,
    const ContactParams p, real lx, real dt, real collision_speed, real* __restrict ofx, real* __restrict ofz,
    real* __restrict oti, real* __restrict otj, real* __restrict ocz, real* __restrict oov,
    std::uint32_t* __restrict oflag) {
  // (Every array a parameter of its own: GCC honours __restrict on parameters, which is what
  // lets it gather from the grains' arrays while it stores to the chunk's.)
  // The body is pair_interaction (physics/pair_interaction.hpp) written out: the same primitives
  // (pair_geometry, relative_velocity, contact_force) and the same selects, in the same order.
  // Calling pair_interaction here gives the same numbers, but GCC 12 then vectorises the loop
  // less well: the contact phase took 8-10 % longer, bed45k 4-7 % (docs/results/performance.md).
  // PairInteraction.TheChunkedKernelIsThePairInteractionBitForBit checks the two agree bit for bit.
  for (std::size_t q = 0; q < m; ++q) {
    const auto i = static_cast<std::int32_t>(ii[q]), j = static_cast<std::int32_t>(jj[q]);  // signed: gathers take int32 offsets
    const real dx = min_image(x[i] - x[j], lx);
    const real dz = z[i] - z[j];
    const real ri = r[i], rj = r[j];
    const real rsum = ri + rj;
    const real d2 = dx * dx + dz * dz;
    const bool own = static_cast<std::uint32_t>(j) < owned;
    const bool touch = own && d2 < rsum * rsum;
    const real dist = std::sqrt(touch ? d2 : real(1));
    const PairGeometry geo = pair_geometry(dx, dz, dist, ri, rj);
    const RelativeVelocity rv = relative_velocity(geo.nx, geo.nz, vx[i] - vx[j], vz[i] - vz[j], ri, w[i], rj, w[j]);
    const real h0 = hist[q];
    // (kScaled: p.damping_ratio > 0, so contact_with_mass straight away, without pair_contact's test)
    const ContactParams& pq = kScaled ? contact_with_mass(p, pair_mass(im[i], im[j])) : p;
    const ContactForce f = contact_force(pq, geo.overlap, rv.vn, rv.vt, h0, dt);
    hist[q] = touch ? f.xi : (own ? real(0) : h0);
    // Zero for a pair that does not touch, so that the second pass adds without a branch.
    ofx[q] = touch ? f.fn * geo.nx - f.ft * geo.nz : real(0);
    ofz[q] = touch ? f.fn * geo.nz + f.ft * geo.nx : real(0);
    oti[q] = touch ? ri * f.ft : real(0);
    otj[q] = touch ? rj * f.ft : real(0);
    ocz[q] = z[j] + dz * (rj / rsum);
    oov[q] = touch ? geo.overlap : real(0);
    oflag[q] = static_cast<std::uint32_t>(touch) |
               (static_cast<std::uint32_t>(touch && h0 == 0 && -rv.vn > collision_speed) << 1);
  }
}

#define RIPPLES_PAIR_CHUNK_PARAMS                                                                                    \
  std::size_t m, const std::uint32_t *__restrict ii, const std::uint32_t *__restrict jj, real *__restrict hist,     \
      const real *__restrict x, const real *__restrict z, const real *__restrict vx, const real *__restrict vz,   \
      const real *__restrict w, const real *__restrict r, const real *__restrict im, std::uint32_t owned,          \
      const ContactParams p, real lx, real dt, real collision_speed, real *__restrict ofx, real *__restrict ofz,   \
      real *__restrict oti, real *__restrict otj, real *__restrict ocz, real *__restrict oov,                      \
      std::uint32_t *__restrict oflag
#define RIPPLES_PAIR_CHUNK_ARGS \
  m, ii, jj, hist, x, z, vx, vz, w, r, im, owned, p, lx, dt, collision_speed, ofx, ofz, oti, otj, ocz, oov, oflag
RIPPLES_CLONES __attribute__((flatten)) void pair_chunk(RIPPLES_PAIR_CHUNK_PARAMS) {
  pair_chunk_body<false>(RIPPLES_PAIR_CHUNK_ARGS);
}
RIPPLES_CLONES __attribute__((flatten)) void pair_chunk_scaled(RIPPLES_PAIR_CHUNK_PARAMS) {
  pair_chunk_body<true>(RIPPLES_PAIR_CHUNK_ARGS);
}
#undef RIPPLES_PAIR_CHUNK_PARAMS
#undef RIPPLES_PAIR_CHUNK_ARGS

// Contacts of grains [begin, end) with their partners below `owned` (each pair under its lower
// index i); pairs whose partner is at or beyond `owned` belong to another thread's block and are
// appended to `foreign` instead (the serial call passes owned = n: there are none).
ContactStats pair_block(std::size_t begin, std::size_t end, std::size_t owned, const Arrays& a,
                        const ContactParams& p, real lx, real dt, std::vector<real>* collisions,
                        real collision_speed, std::vector<ForeignPair>* foreign) {
  ContactStats st;
  ChunkOut out;
  const real log_speed = collisions ? collision_speed : std::numeric_limits<real>::infinity();
  const auto own = static_cast<std::uint32_t>(owned);
  std::size_t i = begin;
  while (i < end) {
    // The chunk: grains [i, i1) with at most kChunkPairs pairs between them.
    const std::uint32_t k0 = a.start[i];
    std::size_t i1 = i;
    while (i1 < end && a.start[i1 + 1] - k0 <= kChunkPairs) ++i1;
    if (i1 == i) {  // a grain with more partners than a chunk holds (a very polydisperse bed)
      real fxi = 0, fzi = 0, tqi = 0;
      for (std::uint32_t k = a.start[i]; k < a.start[i + 1]; ++k) {
        const std::uint32_t j = a.partner[k];
        if (j >= owned) {
          foreign->push_back({static_cast<std::uint32_t>(i), k});
          continue;
        }
        real fxk, fzk, tqk;
        if (!pair_force(a, k, i, j, p, lx, dt, fxk, fzk, tqk, st, collisions, collision_speed)) continue;
        fxi += fxk;
        fzi += fzk;
        tqi += tqk;
      }
      a.fx[i] += fxi;
      a.fz[i] += fzi;
      a.tq[i] += tqi;
      ++i;
      continue;
    }
    const std::size_t m = a.start[i1] - k0;
    (p.damping_ratio > 0 ? pair_chunk_scaled : pair_chunk)(m, a.first + k0, a.partner + k0, a.hist + k0, a.x, a.z,
                                                         a.vx, a.vz, a.w, a.r, a.im, own, p, lx, dt, log_speed, out.fx,
                                                         out.fz, out.ti, out.tj, out.cz, out.overlap, out.flag);
    // The loads, in the order of the list. A pair that does not touch adds zeros (no branch);
    // the pairs set aside and the collisions are rare.
    std::size_t contacts = 0;
    real max_overlap = st.max_overlap;
    for (; i < i1; ++i) {
      real fxi = 0, fzi = 0, tqi = 0;
      for (std::uint32_t k = a.start[i]; k < a.start[i + 1]; ++k) {
        const std::uint32_t j = a.partner[k];
        const std::size_t q = k - k0;
        if (j >= owned) [[unlikely]] {
          foreign->push_back({static_cast<std::uint32_t>(i), k});
          continue;
        }
        if (out.flag[q] & 2u) [[unlikely]]
          if (a.counts(i, j)) collisions->push_back(out.cz[q]);
        fxi += out.fx[q];
        fzi += out.fz[q];
        tqi += out.ti[q];
        a.fx[j] -= out.fx[q];
        a.fz[j] -= out.fz[q];
        a.tq[j] += out.tj[q];
        contacts += out.flag[q] & static_cast<std::uint32_t>(a.counts(i, j));
        max_overlap = out.overlap[q] > max_overlap ? out.overlap[q] : max_overlap;
      }
      a.fx[i] += fxi;
      a.fz[i] += fzi;
      a.tq[i] += tqi;
    }
    st.contacts += contacts;
    st.max_overlap = max_overlap;
  }
  return st;
}

}  // namespace

void ContactWorkspace::resize(std::size_t threads) {
  if (collisions.size() < threads) collisions.resize(threads);
  if (foreign.size() < threads) foreign.resize(threads);
}

ContactStats compute_pair_contacts(Grains& g, const NeighborList& nl, std::vector<real>& history,
                                   const ContactParams& p, real lx, real dt, ContactWorkspace& ws) {
  const std::size_t n = g.size();
  const int nt = team_size_for(n);
  const bool log = ws.collision_speed >= 0;
  const Arrays a = arrays(g, nl, history);
  if (nt == 1) {
    if (log && ws.collisions.empty()) ws.collisions.resize(1);
    return pair_block(0, n, n, a, p, lx, dt, log ? &ws.collisions[0] : nullptr, ws.collision_speed, nullptr);
  }
  ws.resize(static_cast<std::size_t>(nt));
  std::size_t contacts = 0;
  real max_overlap = 0;
#pragma omp parallel num_threads(nt) reduction(+ : contacts) reduction(max : max_overlap)
  {
#ifdef _OPENMP
    const int t = omp_get_thread_num();
    const int team = omp_get_num_threads();  // may be fewer than asked (OMP_DYNAMIC, limits)
#else
    const int t = 0, team = 1;
#endif
    // Each thread owns a contiguous block of grains (a slab of the box once the grains are
    // sorted by cell) and writes the loads of its own grains only. A pair whose partner lies in
    // a later block is set aside, and those few pairs are done after the barrier by one thread,
    // in the order of the blocks: no buffers to sum, no atomics, deterministic for a given team.
    const auto [begin, end] = grain_block(n, static_cast<std::size_t>(t), static_cast<std::size_t>(team));
    std::vector<ForeignPair>& foreign = ws.foreign[static_cast<std::size_t>(t)];
    foreign.clear();
    std::vector<real>* clog = log ? &ws.collisions[static_cast<std::size_t>(t)] : nullptr;
    ContactStats st = pair_block(begin, end, end, a, p, lx, dt, clog, ws.collision_speed, &foreign);
#pragma omp barrier
#pragma omp master
    {
      std::vector<real>* log0 = log ? &ws.collisions[0] : nullptr;
      for (int u = 0; u < team; ++u) {
        for (const ForeignPair& fp : ws.foreign[static_cast<std::size_t>(u)]) {
          real fxk, fzk, tqk;
          if (!pair_force(a, fp.k, fp.i, a.partner[fp.k], p, lx, dt, fxk, fzk, tqk, st, log0, ws.collision_speed))
            continue;
          a.fx[fp.i] += fxk;
          a.fz[fp.i] += fzk;
          a.tq[fp.i] += tqk;
        }
      }
    }
    contacts += st.contacts;
    max_overlap = std::max(max_overlap, st.max_overlap);
  }
  return {contacts, max_overlap};
}

ContactStats compute_floor_contacts(Grains& g, std::vector<real>& wall_history,
                                    const ContactParams& p, real dt) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(g.owned());  // (ghosts: their owners count them)
  std::size_t contacts = 0;
  real max_overlap = 0;
#pragma omp parallel for schedule(static) if (n >= kParallelMinGrains) \
    reduction(+ : contacts) reduction(max : max_overlap)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const FloorInteraction f = floor_interaction(wall_contact(p, g.inv_mass[i]), g.z[i], g.radius[i], g.fixed[i] == 0,
                                                 g.vx[i], g.vz[i], g.omega[i], wall_history[i], dt);
    if (!f.touch) {
      if (wall_history[i] != 0) wall_history[i] = 0;  // written only when not 0 already
      continue;
    }
    wall_history[i] = f.spring;
    g.fx[i] += f.fx;
    g.fz[i] += f.fz;
    g.torque[i] += f.torque;
    const real overlap = f.overlap;
    ++contacts;
    if (overlap > max_overlap) max_overlap = overlap;
  }
  return {contacts, max_overlap};
}

}  // namespace ripples
