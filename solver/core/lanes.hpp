// Lanes: the pair loops of the total-Lagrangian step over several pairs at once (issue 18).
//
// A particle's pairs are taken kWidth at a time; lane l of a group holds pair slot
// (group start + l). The width is fixed per scalar type, not per instruction set: 2 for double,
// 4 for float (16 bytes: one SSE or NEON register), 1 for the fixed-point scalar. 32-byte lanes
// (4 doubles) were measured slower on the baseline x86-64-v2 build: two registers per lane
// value spilled the 3-D loops (issue 18's closing note). Each lane sums its own pairs in pair
// order and the lanes are then added in one fixed tree (LaneSum), so the bits of a sum depend
// on the width only. The vector type is GCC's generic vector extension, which the compiler
// lowers to whatever the build's instruction set has (SSE on x86-64, VEX-encoded with -mavx,
// NEON on aarch64): the same IEEE operations lane by lane (contraction stays off:
// -ffp-contract=off), so the lane loops' order of operations does not depend on the -m flags.
// Tested for the fixed-point scalar only (its golden across GCC -O0/-O2, Clang and aarch64); the
// double and float loops across instruction sets are not compared by any test yet, and the rest
// of the step (Eigen's small-matrix code) may change order with -mavx.
//
// Fixed point (a class) has no vector type: its width is 1 and Lane<Fixed> is Fixed itself, so
// the same kernels run on it one pair at a time.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "solver/core/types.hpp"

// The lane helpers and the kernels' per-group helpers are always inlined: a lane group passed
// through memory to an out-of-line call costs more than the group's arithmetic.
#define FORGETWIN_LANE_INLINE [[gnu::always_inline]] inline

namespace forgetwin::solver {

template <typename S>
struct LaneTraits {
  static constexpr int kWidth = 1;
  using Type = S;
};

template <>
struct LaneTraits<double> {
  static constexpr int kWidth = 2;
  typedef double Type __attribute__((vector_size(16)));
};

template <>
struct LaneTraits<float> {
  static constexpr int kWidth = 4;
  typedef float Type __attribute__((vector_size(16)));
};

template <typename S>
using Lane = typename LaneTraits<S>::Type;

template <typename S>
inline constexpr int kLaneWidth = LaneTraits<S>::kWidth;

// kWidth consecutive values from `p` (any alignment).
template <typename S>
FORGETWIN_LANE_INLINE Lane<S> LoadLane(const S* p) {
  if constexpr (kLaneWidth<S> == 1) {
    return *p;
  } else {
    Lane<S> v;
    std::memcpy(&v, p, sizeof(v));
    return v;
  }
}

template <typename S>
FORGETWIN_LANE_INLINE void StoreLane(S* p, const Lane<S>& v) {
  if constexpr (kLaneWidth<S> == 1) {
    *p = v;
  } else {
    std::memcpy(p, &v, sizeof(v));
  }
}

// Zero in every lane.
template <typename S>
FORGETWIN_LANE_INLINE Lane<S> ZeroLane() {
  if constexpr (kLaneWidth<S> == 1) {
    return S(0);
  } else {
    return Lane<S>{};
  }
}

// Lane l = value(index[l]): a gather, written as one vector constructor so that the compiler
// builds it in registers (element stores to a vector in memory would stall its load).
template <typename S, typename Index, typename Value>
FORGETWIN_LANE_INLINE Lane<S> GatherLane(const Index* index, Value&& value) {
  if constexpr (kLaneWidth<S> == 1) {
    return value(index[0]);
  } else if constexpr (kLaneWidth<S> == 2) {
    return Lane<S>{value(index[0]), value(index[1])};
  } else if constexpr (kLaneWidth<S> == 4) {
    return Lane<S>{value(index[0]), value(index[1]), value(index[2]), value(index[3])};
  } else {
    static_assert(kLaneWidth<S> == 8);
    return Lane<S>{value(index[0]), value(index[1]), value(index[2]), value(index[3]),
                   value(index[4]), value(index[5]), value(index[6]), value(index[7])};
  }
}

// The sum of the lanes in a fixed pairwise tree: ((l0 + l1) + (l2 + l3)) for four lanes.
template <typename S>
FORGETWIN_LANE_INLINE S LaneSum(const Lane<S>& v) {
  if constexpr (kLaneWidth<S> == 1) {
    return v;
  } else if constexpr (kLaneWidth<S> == 2) {
    return v[0] + v[1];
  } else if constexpr (kLaneWidth<S> == 4) {
    return (v[0] + v[1]) + (v[2] + v[3]);
  } else {
    static_assert(kLaneWidth<S> == 8);
    return ((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + (v[6] + v[7]));
  }
}

// Lane by lane: a where mask < b, else zero (the viscosity's approaching pairs).
template <typename S>
FORGETWIN_LANE_INLINE Lane<S> WhereLess(const Lane<S>& a, const Lane<S>& b, const Lane<S>& value) {
  if constexpr (kLaneWidth<S> == 1) {
    return a < b ? value : S(0);
  } else {
    return a < b ? value : Lane<S>{};
  }
}

// Lane by lane square root (correctly rounded: the same bits as the scalar sqrt).
template <typename S>
FORGETWIN_LANE_INLINE Lane<S> LaneSqrt(const Lane<S>& v) {
  if constexpr (kLaneWidth<S> == 1) {
    using std::sqrt;
    return sqrt(v);
  } else {
    Lane<S> r = v;
    for (int l = 0; l < kLaneWidth<S>; ++l)
      r[l] = std::sqrt(v[l]);
    return r;
  }
}

}  // namespace forgetwin::solver
