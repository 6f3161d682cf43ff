// The regimes of a pair contact and the rule that moves a contact from one to the next
// (docs/sintering.md, "Activation"). Each regime has its own law:
//
//   frictional ──(pair of materials sinters)──> neck ──(below the onset)──> bond
//                                                ^                            │
//                                                └─(sinters)── broken <─(fails)┘
//        frictional: FrictionalLaw (hertz_mindlin.hpp, batched in frictional_batch.hpp)
//        neck:       NeckLaw (neck.hpp), back to neck from a bond when the pair sinters again
//        bond:       BondLaw (bond.hpp), failure by BondFailure ([interaction.bond])
//        broken:     BrokenBondLaw (broken_bond.hpp), a neck again when the pair sinters again
//
// A frictional contact ends when the spheres separate; a neck or a bond holds beyond contact (it
// carries tension), and so does a broken bond, whose crack faces touch about the neck's frozen
// viscous overlap (its law carries compression only).
//
// On a change of regime the tangential history changes meaning: the frictional contact keeps the
// Mindlin displacement xi [m], necks and bonds the tangential force [N] of the same shear spring.
// A neck starts from the frictional spring force k_t xi (Mindlin, k_t = 8 G* sqrt(R* u); zero if
// the pair did not touch at the last step); neck and bond share theirs. A broken bond starts
// from zero (a fresh history) and keeps a tangential force too, which a neck takes over.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "sinterdem/contact/law.hpp"
#include "sinterdem/core/vec3.hpp"

namespace sdem {

// Regime of a pair contact, stored as a byte per pair (PairContacts::state).
enum ContactState : std::uint8_t {
    kFrictional = 0,  // Kelvin–Voigt + Mindlin/Coulomb (before sintering, unbonded)
    kNeck = 1,        // sintering neck: Maxwell normal + sintering force, Maxwell shear
    kBond = 2,        // cohesive bond after sintering (or at a_max): the neck's springs on u - u_v
    kBroken = 3,      // a bond past its failure criterion: compression and Coulomb on u - u_v
};

// The regime is per-contact history too (a bond stays a bond across a rebuild).
inline constexpr std::array<HistoryField, 1> kRegimeHistory{{{"state", OnSwap::Keep}}};

// The regime of a contact whose previous regime was PREVIOUS, when its pair of materials sinters
// (SINTERING) or not at the current temperature, and FAILED: a bond that met its failure
// criterion (BondFailure) at this step.
inline std::uint8_t next_state(std::uint8_t previous, bool sintering, bool failed = false) {
    if (sintering) return kNeck;
    if (failed && previous == kBond) return kBroken;
    if (previous == kNeck) return kBond;
    return previous;
}

// Whether a contact in STATE keeps its law once the spheres no longer overlap.
inline bool holds_beyond_contact(std::uint8_t state) {
    return state != kFrictional;
}

// Whether a contact in STATE is a neck or a bond (counted and written as one).
inline bool is_bonded(std::uint8_t state) {
    return state == kNeck || state == kBond;
}

// The tangential history of a contact that changes from PREVIOUS to STATE (see top): HISTORY has
// been rotated into the current tangent plane; TOUCHED says whether the pair touched at the last
// step; G_STAR, R_STAR and U (overlap) give the Mindlin stiffness of the frictional contact.
inline void carry_shear_history(std::uint8_t previous, std::uint8_t state, bool touched, double g_star,
                                double r_star, double u, Vec3& history) {
    if (state != previous && previous == kFrictional)
        history = touched ? (8.0 * g_star * std::sqrt(r_star * std::max(u, 0.0))) * history : Vec3{};
    if (state == kBroken && previous != kBroken) history = Vec3{};
}

}  // namespace sdem
