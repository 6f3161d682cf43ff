// The lane types of the lane-generic kernels (contact/geometry.hpp, contact/frictional_law.hpp):
// code written once as a template over a lane type V runs one contact per value with V = double
// (the scalar path, and the loops the compiler vectorises, one build per instruction set) and
// eight at once with V = simd::avx512::Lanes (avx512_lanes.hpp, the AVX-512 kernels).
//
// A lane type has +, -, * and / (also with a double on the left, which every lane takes), unary -,
// and the comparisons <, >, <=, >=, == and != (also with a double on the right), which give its
// mask type (bool for double), lane by lane with the IEEE semantics of the scalar operators
// (ordered, but != true on NaN). Two free functions complete it, found by argument-dependent
// lookup for class lane types and declared here for double:
//   sqrt(x)            the correctly rounded square root, lane by lane;
//   select(m, a, b)    m ? a : b, lane by lane: a branch of the scalar law as the value it picks.
// With these alone, a template does the same IEEE operations in the same order for every lane
// type, so its results agree to the bit (no fused multiply-adds: -ffp-contract=off).
//
// Internal linkage (an unnamed namespace), builtins only: the kernels built for one instruction
// set include this (README.md).
#pragma once

namespace sdem::simd {
namespace {

inline double sqrt(double x) {
    return __builtin_sqrt(x);
}
inline double select(bool m, double a, double b) {
    return m ? a : b;
}

}  // namespace
}  // namespace sdem::simd
