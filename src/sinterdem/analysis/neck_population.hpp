// Which population a sintering neck (a pair not in the frictional regime) belongs to, for the neck
// statistics of the outputs (necks.csv "population", summary.json "neck_stress_active").
//
// The paper evaluates its neck stresses (Eq. 9–12) "for all active interparticle cohesive necks,
// thus for those ... [whose] neck radius a has not achieved an equilibrium state yet": the active
// population. The others are necks at equilibrium (a has reached a_max = r_min sin(Ψ/2), Eq. 8, and
// no longer grows) and cohesive bonds (the pair cooled below its sintering onset).
//
//   active       regime kNeck, not in equilibrium
//   equilibrium  regime kNeck and PairContacts::equilibrium (a reached a_max at some time)
//   bond         regime kBond
//
// Equilibrium is the neck's own state (contact/sintering.hpp, advance_neck), so the population is
// the one the neck law acts on.
#pragma once

#include <cstddef>
#include <cstdint>

namespace sdem {

class Simulation;

// The codes are necks.vtu's population values.
enum class NeckPopulation : std::uint8_t { kNone = 0, kActive = 1, kEquilibrium = 2, kBond = 3 };

// The population of pair K of sim.pairs() (kNone for a frictional or unbonded pair).
NeckPopulation neck_population(const Simulation& sim, std::size_t k);

inline bool neck_is_active(const Simulation& sim, std::size_t k) {
    return neck_population(sim, k) == NeckPopulation::kActive;
}

// "active", "equilibrium", "bond" (or "" for kNone): the values of necks.csv's population column.
const char* neck_population_name(NeckPopulation p);

}  // namespace sdem
