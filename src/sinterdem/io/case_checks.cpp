// Checks that need several sections of the case at once: every material that particles use has a
// finite modulus and an [[interaction]] with every partner it can touch, every particle's mass and
// moment of inertia are normal doubles, and no stage temperature shrinks a radius to nothing.
#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "sinterdem/core/constants.hpp"
#include "sinterdem/io/case_parser.hpp"

namespace sdem::case_detail {

// Particle materials, in order of first use (records or generated phases).
std::vector<std::string> Parser::particle_materials() const {
    std::vector<std::string> used;
    auto use = [&](const std::string& m) {
        if (std::find(used.begin(), used.end(), m) == used.end()) used.push_back(m);
    };
    for (const ParticleRecord& r : c_.particles.records) use(r.material);
    if (c_.particles.generate)
        for (const PhaseConfig& ph : c_.particles.generate->phases) use(ph.material);
    return used;
}

// Checks that need both the particles and the rest of the case.
void Parser::check_particle_materials() {
    const std::vector<std::string> used = particle_materials();

    for (const std::string& m : used) {
        const auto k = static_cast<std::size_t>(c_.material_index(m));
        if (!std::isfinite(c_.materials[k].young_modulus)) {
            std::string key = fmt::format("material[{}].young_modulus", k);
            fail(
                c_.line_of(key), key,
                fmt::format("material '{}' is used by particles, so expected a finite young_modulus > 0 (Pa; "
                            "inf is for rigid walls only), got inf",
                            m));
        }
    }

    auto covered = [&](const std::string& a, const std::string& b) {
        return std::any_of(c_.interactions.begin(), c_.interactions.end(), [&](const InteractionConfig& ia) {
            return (ia.material_a == a && ia.material_b == b) || (ia.material_a == b && ia.material_b == a);
        });
    };
    auto missing = [&](int line, const std::string& key, const std::string& a, const std::string& b,
                       const std::string& why) {
        fail(line, key,
             fmt::format("materials '{}' and '{}' can touch ({}) but no [[interaction]] covers them; add an "
                         "[[interaction]] with materials = [{}, {}]",
                         a, b, why, quoted(a), quoted(b)));
    };
    for (std::size_t i = 0; i < used.size(); ++i)
        for (std::size_t j = i; j < used.size(); ++j)
            if (!covered(used[i], used[j]))
                missing(particles_line_, particles_key_, used[i], used[j],
                        i == j ? fmt::format("particles of '{}'", used[i])
                               : fmt::format("particles of both materials"));
    for (std::size_t w = 0; w < c_.walls.size(); ++w)
        for (const std::string& m : used)
            if (!covered(m, c_.walls[w].material)) {
                std::string key = fmt::format("wall[{}].material", w);
                missing(c_.line_of(key), key, m, c_.walls[w].material,
                        fmt::format("particles of '{}' and wall '{}'", m, c_.walls[w].name));
            }
}

// A radius such as 1e-100 m passes "> 0" but gives a moment of inertia that underflows to 0 (and
// an infinite angular acceleration); 1e100 m overflows the mass. Both must be normal doubles.
void Parser::check_particle_masses() const {
    for (const ParticleRecord& r : c_.particles.records) {
        const MaterialConfig& m = c_.materials[static_cast<std::size_t>(c_.material_index(r.material))];
        const double mass = m.density * 4.0 / 3.0 * kPi * r.radius * r.radius * r.radius;
        const double inertia = 0.4 * mass * r.radius * r.radius;
        if (!std::isnormal(mass) || !std::isnormal(inertia))
            throw InputError(input_error_message(
                c_.particles.file, r.line, "radius",
                fmt::format(
                    "particle {} of radius {} m and density {} kg/m^3 (material '{}') has a mass of {} kg "
                    "and "
                    "a moment of inertia of {} kg m^2; expected a radius at which both are finite and not "
                    "below {} (the smallest normal double)",
                    r.id, r.radius, m.density, m.name, mass, inertia, std::numeric_limits<double>::min())));
    }
}

// Radii, and die radii with a thermal_expansion, scale with 1 + alpha (T - T_ref); at a stage
// temperature where that is <= 0 they would vanish. The ramps are linear, so their ends suffice.
void Parser::check_thermal_factors() const {
    struct Scaled {
        std::string what;  // for the message
        double alpha, reference;
    };
    std::vector<Scaled> scaled;
    for (const std::string& name : particle_materials()) {
        const MaterialConfig& m = c_.materials[static_cast<std::size_t>(c_.material_index(name))];
        scaled.push_back(
            {fmt::format("the radii of material '{}'", name), m.thermal_expansion, m.reference_temperature});
    }
    for (const WallConfig& w : c_.walls)
        if (w.thermal_expansion)
            scaled.push_back({fmt::format("the radius of the cylinder wall '{}'", w.name),
                              *w.thermal_expansion,
                              c_.materials[static_cast<std::size_t>(c_.material_index(w.material))]
                                  .reference_temperature});
    for (std::size_t k = 0; k < c_.stages.size(); ++k) {
        const StageConfig& st = c_.stages[k];
        for (const double t : {st.temperature_start, st.temperature_end})
            for (const Scaled& x : scaled) {
                const double factor = 1.0 + x.alpha * (t - x.reference);
                if (factor > 0.0 && std::isfinite(factor)) continue;
                const std::string key = fmt::format("stage[{}].temperature", k);
                const int line =
                    c_.line_of(key) > 0 ? c_.line_of(key) : c_.line_of(fmt::format("stage[{}]", k));
                fail(line, key,
                     fmt::format(
                         "at {} K {} would be scaled by 1 + alpha (T - T_ref) = 1 + {} x ({} - {}) = {}; "
                         "expected temperatures at which this factor stays > 0",
                         t, x.what, x.alpha, t, x.reference, factor));
            }
    }
}

}  // namespace sdem::case_detail
