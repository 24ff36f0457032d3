// Lines 8-12 of Tables 2-3 for one point, written once for every dense kernel agent (the scalar
// KernelAgent of agents.hpp and the vector-action VectorAolspi of vector_agents.hpp): the
// sparsification test, and on admission the growth of the TD system (20)/(25)-(28) with the
// extrapolation (29)-(32) (TdSystem::grow), the rule's update and the dictionary's append.
#pragma once

#include "lspi/dictionary.hpp"
#include "lspi/kernel.hpp"
#include "lspi/sparsification.hpp"
#include "lspi/td_system.hpp"

namespace lspi::detail {

// Leaves kappa(x_l, point) over the dictionary as it is afterwards in similarities.head(size).
// `make_room(entries)` is called, before anything changes, when the dictionary is full; it must
// give every part (dictionary, rule, system, similarities, the agent's workspace) room for
// `entries` entries, so that the growth below allocates nothing and a bad_alloc changes nothing.
// It may move `similarities` (kept), so no view of them is held across it.
template <class MakeRoom>
void consider_point(const Kernel& kernel, Dictionary& dictionary, SparsificationRule& rule, TdSystem& td,
                    Vector& similarities, double trust_radius, ConstVectorRef point, MakeRoom&& make_room) {
  const Index n = dictionary.size();
  kernel.similarities(dictionary.points(), point, similarities.head(n));
  if (!rule.admits(similarities.head(n))) return;
  if (n + 1 > dictionary.capacity()) make_room(grown_capacity(dictionary.capacity(), n + 1));
  const auto w = similarities.head(n);
  td.grow(w, trust_radius);  // (20)/(25)-(28) with (29)-(32)
  rule.added(w);
  dictionary.append(point);
  similarities[n] = 1.0;  // kappa(x, x) of a unit-norm kernel: the new entry's own similarity
}

// The shared part of a kernel agent's reservation for `entries` entries (after its own
// workspace): similarities, dictionary, rule and system, each strong on its own and only adding
// capacity.
inline void reserve_dictionary(Index entries, Vector& similarities, Dictionary& dictionary, SparsificationRule& rule,
                               TdSystem& td) {
  if (similarities.size() < entries + 1) {
    Vector grown(entries + 1);
    grown.head(similarities.size()) = similarities;
    similarities.swap(grown);
  }
  dictionary.reserve(entries);
  rule.reserve(entries);
  td.reserve(entries * td.block_size());
}

// The replay part of a restore_dictionary (KernelAgent, VectorAolspi): `points` (one per row, in
// insertion order, checked by the caller) inserted into `dictionary` (empty, of their dimension),
// through `rule` (a cleared clone of the agent's, which rebuilds its state: ALD's Cholesky factor;
// ALD refuses a point dependent on the ones before it), with `similarities` as their workspace.
// Capacities as a learning run that reached that size has them (grown by the same factor), so
// that later growth, the strides of ALD's K^{-1} products, and so their rounding, are the same;
// the rule is not reserved up front for the same reason.
inline void replay_dictionary(ConstMatrixRef points, const Kernel& kernel, Dictionary& dictionary,
                              SparsificationRule& rule, Vector& similarities) {
  const Index m = points.rows();
  dictionary.reserve(grown_capacity(0, m));
  similarities = Vector(grown_capacity(0, m) + 1);
  Vector point(points.cols());
  for (Index i = 0; i < m; ++i) {
    point = points.row(i).transpose();
    auto w = similarities.head(i);
    kernel.similarities(dictionary.points(), point, w);
    rule.insert(w);
    dictionary.append(point);
  }
}

}  // namespace lspi::detail
