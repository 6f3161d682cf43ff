// Every pair contact law, once: what iterates the laws (the checkpoint's compile-time check that
// each declared history field is saved and carried, driver/checkpoint.cpp) reads this list, so a
// new law is registered here with one line (docs/adding-a-contact-law.md).
#pragma once

#include <tuple>

#include "sinterdem/contact/bond.hpp"
#include "sinterdem/contact/broken_bond.hpp"
#include "sinterdem/contact/hertz_mindlin.hpp"
#include "sinterdem/contact/neck.hpp"

namespace sdem {

using PairLaws = std::tuple<FrictionalLaw, NeckLaw, BondLaw, BondFailure, BrokenBondLaw>;

}  // namespace sdem
