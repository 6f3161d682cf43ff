#include "sinterdem/driver/snapshot.hpp"

#include <algorithm>
#include <array>
#include <filesystem>
#include <map>
#include <numeric>
#include <vector>

#include "sinterdem/analysis/neck_population.hpp"
#include "sinterdem/analysis/statistics.hpp"
#include "sinterdem/analysis/stress.hpp"
#include "sinterdem/core/constants.hpp"
#include "sinterdem/output/atomic_file.hpp"
#include "sinterdem/output/csv.hpp"
#include "sinterdem/output/vtu.hpp"

namespace sdem {

namespace {

nlohmann::json matrix_json(const Mat3& m) {
    nlohmann::json a = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) a.push_back({m.m[r][0], m.m[r][1], m.m[r][2]});
    return a;
}

nlohmann::json stats_json(const SampleStatistics& s) {
    nlohmann::json j;
    j["count"] = s.count;
    if (s.count == 0) {
        j["mean"] = j["std"] = j["min"] = j["max"] = j["p01"] = j["p99"] = nullptr;
    } else {
        j["mean"] = s.mean;
        j["std"] = s.std;
        j["min"] = s.min;
        j["max"] = s.max;
        j["p01"] = s.p01;
        j["p99"] = s.p99;
    }
    return j;
}

}  // namespace

nlohmann::json write_snapshot(RunFolder& folder, const Simulation& sim, const std::string& stage) {
    const auto& p = sim.particles();
    const auto& mats = sim.materials();
    const std::vector<Mat3> stress = particle_stresses(sim);
    std::vector<std::size_t> order(p.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return p.id[a] < p.id[b]; });

    std::string csv =
        "id,material,x,y,z,radius,vx,vy,vz,wx,wy,wz,sxx,syy,szz,sxy,sxz,syz,hydrostatic,von_mises\n";
    std::vector<Vec3> points;
    VtuField f_radius{"radius", 1, {}}, f_vel{"velocity", 3, {}}, f_stress{"stress", 9, {}},
        f_hyd{"hydrostatic", 1, {}}, f_vm{"von_mises", 1, {}};
    VtuIntField f_mat{"material", 1, {}}, f_id{"id", 1, {}};
    std::map<std::string, std::vector<double>> hyd_by_material;
    std::vector<double> hyd_all;
    for (std::size_t i : order) {
        const Mat3 s = stress[i].symmetric();
        const double h = s.trace() / 3.0, vm = von_mises(s);
        csv_append(csv, p.id[i]);
        csv_append(csv, std::string_view(mats[sim.case_material(i)].name));
        for (int k = 0; k < 3; ++k) csv_append(csv, p.x[i][k]);
        csv_append(csv, p.radius[i]);
        for (int k = 0; k < 3; ++k) csv_append(csv, p.v[i][k]);
        for (int k = 0; k < 3; ++k) csv_append(csv, p.w[i][k]);
        for (auto [r, c] : {std::pair{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}})
            csv_append(csv, s.m[r][c]);
        csv_append(csv, h);
        csv_append(csv, vm);
        csv += '\n';
        points.push_back(p.x[i]);
        f_radius.values.push_back(p.radius[i]);
        for (int k = 0; k < 3; ++k) f_vel.values.push_back(p.v[i][k]);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) f_stress.values.push_back(s.m[r][c]);
        f_hyd.values.push_back(h);
        f_vm.values.push_back(vm);
        f_mat.values.push_back(sim.case_material(i));
        f_id.values.push_back(p.id[i]);
        hyd_all.push_back(h);
        hyd_by_material[mats[sim.case_material(i)].name].push_back(h);
    }
    const std::string dir = "snapshots/" + stage + "/";
    std::filesystem::create_directories(folder.path(dir));
    auto write = [&](const std::string& name, const std::string& content) {
        folder.record(dir + name);
        write_file_atomically(folder.path(dir + name), content);
    };
    write("particles.csv", csv);
    write("particles.vtu", points_vtu(points, {f_radius, f_vel, f_stress, f_hyd, f_vm}, {f_mat, f_id}));
    // Necks (bonded contacts, paper Eq. 9–12): sigma = F / (pi a^2), tension positive; the
    // Maxwell / elastic force is repulsive-positive, so its stress is -F_M / A.
    std::vector<std::size_t> rank(p.size());
    for (std::size_t k = 0; k < order.size(); ++k) rank[order[k]] = k;
    const auto& pl = sim.pairs();
    const auto& pc = sim.pair_contacts();
    // population: active / equilibrium / bond (analysis/neck_population.hpp); the active necks
    // are the paper's Eq. 9–12 population and get their own statistics.
    std::string necks = "i,j,neck_radius,sigma_sint,sigma_ve,sigma_total,population\n";
    std::vector<double> active_sint, active_ve, active_tot;
    std::vector<std::array<std::int64_t, 2>> lines;
    VtuField n_a{"neck_radius", 1, {}}, n_sint{"sigma_sint", 1, {}}, n_ve{"sigma_ve", 1, {}},
        n_tot{"sigma_total", 1, {}};
    // necks.vtu's population: the NeckPopulation code, 1 active, 2 equilibrium, 3 bond.
    VtuIntField n_pop{"population", 1, {}};
    // Broken bonds (docs/cracks.md), as lines of their own in broken_bonds.vtu.
    std::vector<std::array<std::int64_t, 2>> broken;
    VtuField b_a{"neck_radius", 1, {}};
    for (std::size_t k = 0; k < pl.size(); ++k) {
        if (pc.state[k] == kBroken) {
            const std::size_t a = pl.owner[k], b = pl.partner[k];
            broken.push_back({static_cast<std::int64_t>(rank[a]), static_cast<std::int64_t>(rank[b])});
            b_a.values.push_back(pc.neck_radius[k] * (p.radius[a] + p.radius[b]));
        }
        if (!is_bonded(pc.state[k])) continue;
        const std::size_t a = pl.owner[k], b = pl.partner[k];
        const double r = pc.neck_radius[k] * (p.radius[a] + p.radius[b]), area = kPi * r * r;
        const double s_sint = pc.normal_sintering[k] / area, s_ve = -pc.normal_elastic[k] / area;
        csv_append(necks, p.id[a]);
        csv_append(necks, p.id[b]);
        csv_append(necks, r);
        csv_append(necks, s_sint);
        csv_append(necks, s_ve);
        csv_append(necks, s_sint + s_ve);
        const NeckPopulation population = neck_population(sim, k);
        csv_append(necks, std::string_view(neck_population_name(population)));
        necks += '\n';
        if (population == NeckPopulation::kActive) {
            active_sint.push_back(s_sint);
            active_ve.push_back(s_ve);
            active_tot.push_back(s_sint + s_ve);
        }
        lines.push_back({static_cast<std::int64_t>(rank[a]), static_cast<std::int64_t>(rank[b])});
        n_a.values.push_back(r);
        n_sint.values.push_back(s_sint);
        n_ve.values.push_back(s_ve);
        n_tot.values.push_back(s_sint + s_ve);
        n_pop.values.push_back(static_cast<std::int64_t>(population));
    }
    write("necks.csv", necks);
    write("necks.vtu", lines_vtu(points, lines, {n_a, n_sint, n_ve, n_tot}, {n_pop}));
    if (sim.bonds_can_break()) write("broken_bonds.vtu", lines_vtu(points, broken, {b_a}, {}));

    const MacroStress ms = rve_stress_from_contacts(sim);
    nlohmann::json snap;
    snap["time"] = sim.time();
    snap["temperature"] = sim.temperature();
    snap["relative_density"] = sim.solid_volume() / sim.rve_volume();
    snap["rve"] = sim.rve_is_specimen() ? "specimen" : "walls";
    snap["macro_stress"] = {{"total", matrix_json(ms.total.symmetric())},
                            {"sintering", matrix_json(ms.sintering.symmetric())},
                            {"viscoelastic", matrix_json(ms.viscoelastic.symmetric())}};
    nlohmann::json hyd;
    hyd["all"] = stats_json(sample_statistics(hyd_all));
    for (const auto& m : mats)
        if (hyd_by_material.count(m.name))
            hyd[m.name] = stats_json(sample_statistics(hyd_by_material[m.name]));
    snap["particle_hydrostatic"] = hyd;
    snap["neck_stress"] = {{"total", stats_json(sample_statistics(n_tot.values))},
                           {"sintering", stats_json(sample_statistics(n_sint.values))},
                           {"viscoelastic", stats_json(sample_statistics(n_ve.values))}};
    snap["neck_stress_active"] = {{"total", stats_json(sample_statistics(active_tot))},
                                  {"sintering", stats_json(sample_statistics(active_sint))},
                                  {"viscoelastic", stats_json(sample_statistics(active_ve))}};
    return snap;
}

}  // namespace sdem
