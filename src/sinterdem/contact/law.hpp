// What every pair contact law returns, and how it declares the per-contact history it keeps.
//
// A law is a struct with a Params struct, a History struct (references into the pair's arrays of
// PairContacts), a static `history` table and one static evaluate(params, kinematics, dt, history)
// that returns a ContactForce (FrictionalLaw is batched instead: frictional_batch.hpp). The force
// pass adds F = F_t − F_n n on i and its negative on j, and the torques d_i n × F_t on i and
// d_j n × F_t on j (geometry.hpp).
//
// Sign convention (docs/sign-conventions.md): normal forces > 0 repulsive, the sintering force
// > 0 attractive; the tangential force acts on i.
#pragma once

#include <cstdint>
#include <string_view>

#include "sinterdem/core/vec3.hpp"

namespace sdem {

struct ContactForce {
    double normal_total = 0.0;      // F_n with its dashpot [N], > 0 repulsive
    double normal_elastic = 0.0;    // elastic (Hertz / Maxwell) part [N], > 0 repulsive
    double normal_sintering = 0.0;  // sintering driving force [N], > 0 attractive
    Vec3 tangential{};              // F_t on i [N]
};

// How a history quantity changes when the pair's order swaps (i <-> j): a vector "of j relative
// to i" changes sign, a scalar stays.
enum class OnSwap : std::int8_t { Keep = 1, Negate = -1 };

// One per-contact history quantity of a law, by the name of its array in PairContacts.
struct HistoryField {
    std::string_view name;
    OnSwap swap;
};

}  // namespace sdem
