#include "sinterdem/driver/runner.hpp"

#include <omp.h>

#include <algorithm>
#include <filesystem>

#include "sinterdem/analysis/elastic_probe.hpp"
#include "sinterdem/analysis/stress.hpp"
#include "sinterdem/driver/guards.hpp"
#include "sinterdem/driver/history_columns.hpp"
#include "sinterdem/io/case_writer.hpp"
#include "sinterdem/output/csv.hpp"

namespace sdem {

namespace {

// Position of a plane along the coordinate axis closest to its normal (its z for a punch), or
// along the normal for a tilted plane.
double plane_position(const Wall& w) {
    const Vec3& n = w.normal;
    const Vec3 a{std::abs(n.x), std::abs(n.y), std::abs(n.z)};
    const int k = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
    return a[k] > 1.0 - 1e-12 ? w.point[k] : dot(w.point, n);
}

}  // namespace

std::string Runner::resolved_case_text(double dt) const {
    Case resolved = sim_.config();
    resolved.simulation.neighbor_skin = sim_.skin();
    // A generated specimen (specimen.csv of this folder) is named relative to the folder, where
    // the resolved case lies, so that the folder can be moved and still reruns.
    const std::filesystem::path specimen =
        std::filesystem::absolute(folder_.path("specimen.csv")).lexically_normal();
    if (!resolved.particles.file.empty() &&
        std::filesystem::path(resolved.particles.file).lexically_normal() == specimen)
        resolved.particles.file = "specimen.csv";
    std::string text;
    if (explicit_dt_ <= 0.0)
        text +=
            fmt::format("# time_step = \"auto\": {:.6g} s at the start of the run (see summary.json)\n", dt);
    if (sim_.mass_scaling_auto())
        text += fmt::format(
            "# mass_scaling = \"auto\": per particle, {:.6g} to {:.6g} at the start of the run (see "
            "summary.json)\n",
            sim_.mass_scaling_min(), sim_.mass_scaling());
    return text + case_to_toml(resolved);
}

void Runner::write_resolved_case() {
    folder_.record("case.toml");
    write_file_atomically(folder_.path("case.toml"), resolved_case_text(dt_));
}

void Runner::open_logs() {
    std::vector<std::string> walls;
    for (const auto& w : sim_.walls()) walls.push_back(w.name);
    std::string header;
    for (const std::string& c : history_columns(walls, cracks_.enabled()))
        header += (header.empty() ? "" : ",") + c;
    if (cracks_.enabled()) {
        folder_.record("cracks.csv");
        cracks_.open(folder_.path("cracks.csv"));
    }
    folder_.record("history.csv");
    history_.open(folder_.path("history.csv"), header);
    if (!track_ids_.empty()) {
        folder_.record("track.csv");
        track_.open(folder_.path("track.csv"), "time,step,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz");
    }
}

void Runner::write_history_row() {
    const MacroStress s = rve_stress_from_contacts(sim_);
    const Mat3 t = s.total.symmetric();
    std::string row;
    csv_append(row, sim_.time());
    csv_append(row, sim_.steps());
    csv_append(row, std::string_view(sim_.config().stages[sim_.stage()].name));
    csv_append(row, sim_.temperature());
    csv_append(row, sim_.solid_volume() / sim_.rve_volume());
    for (auto [r, c] : {std::pair{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}}) csv_append(row, t.m[r][c]);
    for (int d = 0; d < 3; ++d) csv_append(row, s.sintering.m[d][d]);
    for (int d = 0; d < 3; ++d) csv_append(row, s.viscoelastic.m[d][d]);
    csv_append(row, sim_.kinetic_energy());
    csv_append(row, sim_.contact_count());
    csv_append(row, sim_.neck_count());
    csv_append(row, dt_);
    // Both ratios are taken against the largest load the run has carried so far, so that an
    // unloaded specimen at rest does not read as dynamic just because its stored energy is ~0.
    const double ke = sim_.fluctuating_kinetic_energy(), ee = sim_.elastic_energy();
    const Simulation::ForceBalance fb = sim_.force_balance();
    max_elastic_ = std::max(max_elastic_, ee);
    max_contact_force_ = std::max(max_contact_force_, fb.mean_contact);
    const double ratio = max_elastic_ > 0.0 ? ke / max_elastic_ : 0.0;
    const double ub = max_contact_force_ > 0.0 ? fb.mean_net / max_contact_force_ : 0.0;
    csv_append(row, ee);
    csv_append(row, ratio);
    csv_append(row, ub);
    if (sim_.steps() > 0) note_quasi_static(ratio, ub);
    last_ratio_ = ratio;
    last_unbalanced_ = ub;
    for (const auto& w : sim_.walls()) {
        const double area = sim_.wall_pressure_area(w);
        csv_append(row, area > 0.0 ? w.normal_force / area : 0.0);
        csv_append(row, w.is_plane() ? plane_position(w) : w.radius);
    }
    // Which volume relative_density and the stresses of the row use.
    csv_append(row, std::string_view(sim_.rve_is_specimen() ? "specimen" : "walls"));
    if (cracks_.enabled()) {
        cracks_.check_particles(sim_);
        csv_append(row, cracks_.broken_bonds());
    }
    row += '\n';
    history_.append(row);
    check_plausibility();
    next_history_ = next_history_time(sim_.time());
}

double Runner::next_history_time(double t) const {
    const double h = history_every_, tolerance = 1e-12 * std::abs(t);
    const double k = std::floor((t + tolerance) / h) + 1.0;
    if (k * h > t + tolerance) return k * h;
    return (k + 1.0) * h;
}

void Runner::write_track_rows() {
    if (track_ids_.empty()) return;
    const auto& p = sim_.particles();
    const Vec3 g = sim_.config().simulation.gravity;
    std::string rows;
    for (auto id : track_ids_) {
        const std::int64_t i = sim_.index_of(id);
        if (i < 0) continue;
        const Vec3 f = p.f[i] - p.mass[i] * g;  // contact forces only
        csv_append(rows, sim_.time());
        csv_append(rows, sim_.steps());
        csv_append(rows, id);
        for (const Vec3* q : {&p.x[i], &p.v[i], &p.w[i], &f})
            for (int k = 0; k < 3; ++k) csv_append(rows, (*q)[k]);
        rows += '\n';
    }
    track_.append(rows);
}

nlohmann::json Runner::elastic_probe_json(const std::string& stage) {
    const auto t0 = Clock::now();
    const ElasticProbeResult r = elastic_probe(sim_, dt_);
    nlohmann::json j;
    j["young_modulus"] = r.young_modulus;
    j["poisson_ratio"] = r.poisson_ratio;
    j["stage"] = stage;
    j["c33"] = r.c33;
    j["c13"] = r.c13;
    j["c11_plus_c12"] = r.c11_plus_c12;
    j["isotropy"] = r.isotropy;
    j["axial_isotropic"] = {{"young_modulus", r.young_axial_isotropic},
                            {"poisson_ratio", r.poisson_axial_isotropic}};
    j["lateral_isotropic"] = {{"young_modulus", r.young_lateral_isotropic},
                              {"poisson_ratio", r.poisson_lateral_isotropic}};
    j["strain"] = ElasticProbeOptions{}.strain;
    j["relative_density"] = sim_.solid_volume() / sim_.rve_volume();
    j["converged"] = r.converged;
    j["max_unbalanced_force_ratio"] = r.worst_unbalanced;
    j["steps"] = r.steps;
    j["wall_seconds"] = std::chrono::duration<double>(Clock::now() - t0).count();
    return j;
}

void Runner::write_summary() {
    nlohmann::json j;
    j["steps"] = sim_.steps();
    j["wall_seconds"] = wall_seconds();
    j["time_step"] = dt_;
    j["time_step_min"] = min_dt_;
    j["time_step_max"] = max_dt_;
    j["mass_scaling"] = sim_.mass_scaling();
    j["mass_scaling_min"] = sim_.mass_scaling_min();
    j["mass_scaling_mode"] = sim_.mass_scaling_auto() ? "auto" : "fixed";
    j["quasi_static"] = {{"max_kinetic_elastic_ratio", max_ratio_},
                         {"max_unbalanced_force_ratio", max_unbalanced_},
                         {"limits",
                          {{"kinetic_elastic_ratio", kMaxKineticElasticRatio},
                           {"unbalanced_force_ratio", kMaxUnbalancedForceRatio},
                           {"wall_target", kWallTargetTolerance},
                           {"wall_target_failure", kWallTargetFailure}}},
                         {"stages_exceeding_limits", quasi_static_violations_},
                         {"walls_off_target", walls_off_target_}};
    if (!plausibility_.is_null()) j["plausibility"] = plausibility_;
    j["threads"] = omp_get_max_threads();
    j["particles"] = sim_.particles().size();
    j["neighbor_builds"] = sim_.neighbor_builds();
    j["neighbor_skin"] = sim_.skin();
    j["time"] = sim_.time();
    j["snapshots"] = snapshots_.is_null() ? nlohmann::json::object() : snapshots_;
    if (!specimen_.is_null()) j["specimen"] = specimen_;
    if (!effective_elastic_.is_null()) j["effective_elastic"] = effective_elastic_;
    if (cracks_.enabled()) j["cracks"] = cracks_.summary();
    // "running" while stages remain, then "completed", "interrupted" or "failed".
    j["status"] = status_;
    if (!interrupted_by_.empty()) j["interrupted_by"] = interrupted_by_;
    if (!error_.empty()) j["error"] = error_;
    j["warnings"] = warnings_;  // plausibility warnings of the input (driver/plausibility.hpp)
    folder_.record("summary.json");
    write_file_atomically(folder_.path("summary.json"), j.dump(2) + "\n");
}

}  // namespace sdem
