#include "sinterdem/driver/cracks.hpp"

#include <algorithm>
#include <cmath>

#include "sinterdem/analysis/particle_strength.hpp"
#include "sinterdem/analysis/stress.hpp"
#include "sinterdem/core/constants.hpp"
#include "sinterdem/engine/simulation.hpp"
#include "sinterdem/output/csv.hpp"

namespace sdem {

CrackLog::CrackLog(const Case& c) : case_(c) {
    for (const InteractionConfig& ia : c.interactions) enabled_ = enabled_ || ia.bond.has_value();
    for (const MaterialConfig& m : c.materials) enabled_ = enabled_ || m.tensile_strength.has_value();
}

void CrackLog::open(const std::filesystem::path& path) {
    log_.open(path,
              "time,step,stage,temperature,kind,i,j,x,y,z,normal_stress,shear_stress,neck_radius,material_i,"
              "material_j");
}

void CrackLog::reopen_for_resume(const std::filesystem::path& path, std::uintmax_t bytes) {
    log_.reopen_for_resume(path, bytes);
}

std::string CrackLog::interface_name(int material_i, int material_j) const {
    const std::string& a = case_.materials[std::size_t(material_i)].name;
    const std::string& b = case_.materials[std::size_t(material_j)].name;
    for (const InteractionConfig& ia : case_.interactions)
        if ((ia.material_a == a && ia.material_b == b) || (ia.material_a == b && ia.material_b == a))
            return ia.material_a + "-" + ia.material_b;
    return a + "-" + b;
}

void CrackLog::row(const Simulation& sim, std::string_view kind, std::int64_t i, std::int64_t j,
                   const Vec3& x, double normal, double shear, double neck_radius, int material_i,
                   int material_j) {
    std::string r;
    csv_append(r, sim.time());
    csv_append(r, sim.steps());
    csv_append(r, std::string_view(case_.stages[sim.stage()].name));
    csv_append(r, sim.temperature());
    csv_append(r, kind);
    csv_append(r, i);
    csv_append(r, j);
    csv_append(r, x.x);
    csv_append(r, x.y);
    csv_append(r, x.z);
    csv_append(r, normal);
    csv_append(r, shear);
    if (neck_radius > 0.0)
        csv_append(r, neck_radius);
    else
        csv_append(r, std::string_view());
    csv_append(r, std::string_view(case_.materials[std::size_t(material_i)].name));
    csv_append(r, material_j >= 0 ? std::string_view(case_.materials[std::size_t(material_j)].name)
                                  : std::string_view());
    r += '\n';
    log_.append(r);
}

void CrackLog::record_bonds(Simulation& sim) {
    if (!sim.bonds_can_break()) return;
    const std::vector<BondBreak> breaks = sim.take_bond_breaks();
    for (const BondBreak& b : breaks) {
        row(sim, "neck", b.id_i, b.id_j, b.point, b.normal_stress, b.shear_stress, b.neck_radius,
            b.material_i, b.material_j);
        const std::string stage = case_.stages[sim.stage()].name;
        const std::string name = interface_name(b.material_i, b.material_j);
        nlohmann::json& n = counts_[stage]["neck"][name];
        n = (n.is_number() ? n.get<std::uint64_t>() : 0) + 1;
        ++broken_bonds_;
    }
}

void CrackLog::check_particles(const Simulation& sim) {
    bool any = false;
    for (const MaterialConfig& m : case_.materials) any = any || m.tensile_strength.has_value();
    if (!any) return;
    const std::vector<Mat3> stress = particle_stresses(sim);
    const Particles& p = sim.particles();
    // Storage order changes at rebuilds: the new flags are written in the order of the ids.
    struct Found {
        std::int64_t id;
        std::size_t i;
        double largest, shear;
    };
    std::vector<Found> found;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const MaterialConfig& m = case_.materials[std::size_t(sim.case_material(i))];
        if (!m.tensile_strength) continue;
        const PrincipalStresses s = principal_stresses(stress[i]);
        const double r0 = p.radius0[i];
        const double v = 4.0 / 3.0 * kPi * r0 * r0 * r0;
        const double strength =
            weibull_strength(*m.tensile_strength, m.weibull_modulus, m.weibull_reference_volume, v,
                             strength_draw(case_.simulation.seed, p.id[i]));
        if (!(s.largest > strength)) continue;
        if (std::binary_search(flagged_.begin(), flagged_.end(), p.id[i])) continue;
        found.push_back({p.id[i], i, s.largest, 0.5 * (s.largest - s.smallest)});
    }
    std::sort(found.begin(), found.end(), [](const Found& a, const Found& b) { return a.id < b.id; });
    const std::string stage = case_.stages[sim.stage()].name;
    for (const Found& f : found) {
        const int mat = sim.case_material(f.i);
        row(sim, "particle", f.id, -1, p.x[f.i], f.largest, f.shear, 0.0, mat, -1);
        nlohmann::json& n = counts_[stage]["particle"][case_.materials[std::size_t(mat)].name];
        n = (n.is_number() ? n.get<std::uint64_t>() : 0) + 1;
        flagged_.insert(std::upper_bound(flagged_.begin(), flagged_.end(), f.id), f.id);
    }
}

nlohmann::json CrackLog::summary() const {
    nlohmann::json out = nlohmann::json::object();
    for (std::size_t k = 0; k < case_.stages.size(); ++k) {
        const std::string& stage = case_.stages[k].name;
        nlohmann::json s;
        s["neck"] = nlohmann::json::object();
        s["particle"] = nlohmann::json::object();
        for (const InteractionConfig& ia : case_.interactions)
            if (ia.bond) s["neck"][ia.material_a + "-" + ia.material_b] = 0;
        for (const MaterialConfig& m : case_.materials)
            if (m.tensile_strength) s["particle"][m.name] = 0;
        if (counts_.contains(stage))
            for (const char* kind : {"neck", "particle"})
                if (counts_[stage].contains(kind))
                    for (const auto& [name, n] : counts_[stage][kind].items()) s[kind][name] = n;
        out[stage] = std::move(s);
    }
    return out;
}

nlohmann::json CrackLog::state() const {
    nlohmann::json j;
    j["bytes"] = log_.is_open() ? log_.size() : 0;
    j["broken_bonds"] = broken_bonds_;
    j["flagged"] = flagged_;
    j["counts"] = counts_.is_null() ? nlohmann::json::object() : counts_;
    return j;
}

void CrackLog::restore(const nlohmann::json& j) {
    broken_bonds_ = j.value("broken_bonds", std::uint64_t{0});
    flagged_ = j.value("flagged", std::vector<std::int64_t>{});
    counts_ = j.value("counts", nlohmann::json::object());
}

}  // namespace sdem
