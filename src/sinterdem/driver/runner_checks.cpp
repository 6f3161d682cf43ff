#include "sinterdem/driver/runner.hpp"

#include <algorithm>

#include "sinterdem/core/error.hpp"
#include "sinterdem/driver/guards.hpp"

namespace sdem {

void Runner::check_quasi_static(const std::string& stage) {
    if (!sim_.mass_scaling_auto() && sim_.mass_scaling() == 1.0) return;  // real inertia: a dynamic run
    stage_max_ratio_ = last_ratio_;
    stage_max_unbalanced_ = last_unbalanced_;
    if (stage_max_ratio_ > kMaxKineticElasticRatio || stage_max_unbalanced_ > kMaxUnbalancedForceRatio) {
        fmt::print(
            stderr,
            "sinterdem: WARNING: stage '{}' did not end quasi-static: kinetic/elastic energy {:.3g} "
            "(limit {:.0e}), unbalanced-force ratio {:.3g} (limit {:.0e}); inertia of the scaled "
            "masses (mass scaling {:.3g}) may distort the results. Lower mass_scaling or give a smaller "
            "time_step with mass_scaling = \"auto\".\n",
            stage, stage_max_ratio_, kMaxKineticElasticRatio, stage_max_unbalanced_, kMaxUnbalancedForceRatio,
            sim_.mass_scaling());
        quasi_static_violations_.push_back(stage);
    }
    stage_max_ratio_ = stage_max_unbalanced_ = 0.0;
}

void Runner::check_plausibility(bool record) {
    const PlausibilityState st = measure_plausibility(sim_);
    const std::string bad = implausibility(sim_, st);
    if (!record) {
        if (!bad.empty()) throw RuntimeFailure(bad);
        return;
    }
    nlohmann::json& j = plausibility_;
    if (j.is_null())
        j = {{"max_pair_overlap", 0.0},
             {"max_wall_overlap", 0.0},
             {"max_relative_density", 0.0},
             {"limits",
              {{"pair_overlap", kMaxPairOverlap},
               {"wall_overlap", kMaxWallOverlap},
               {"density_tolerance", kDensityTolerance}}}};
    if (st.max_pair_overlap > j["max_pair_overlap"].get<double>()) {
        j["max_pair_overlap"] = st.max_pair_overlap;
        j["max_pair_overlap_at"] = {{"time", sim_.time()}, {"particles", {st.pair_i, st.pair_j}}};
    }
    if (st.max_wall_overlap > j["max_wall_overlap"].get<double>()) {
        j["max_wall_overlap"] = st.max_wall_overlap;
        j["max_wall_overlap_at"] = {{"time", sim_.time()}, {"particle", st.wall_particle}, {"wall", st.wall}};
    }
    if (st.relative_density > j["max_relative_density"].get<double>()) {
        j["max_relative_density"] = st.relative_density;
        j["max_relative_density_at"] = {{"time", sim_.time()}, {"overlap_margin", st.overlap_margin}};
    }
    if (!bad.empty()) throw RuntimeFailure(bad);
}

void Runner::check_wall_targets(const std::string& stage) {
    std::string far;
    for (const WallTarget& t : wall_targets(sim_)) {
        if (!t.off) continue;
        const std::string what = fmt::format(
            "wall '{}' ends stage '{}' at {:.4g} Pa against its target {:.4g} Pa (t = {} s; tolerance {} "
            "of "
            "{:.4g} Pa)",
            t.wall, stage, t.pressure, t.target, sim_.time(),
            t.far ? kWallTargetFailure : kWallTargetTolerance, t.scale);
        walls_off_target_.push_back({{"stage", stage},
                                     {"wall", t.wall},
                                     {"pressure", t.pressure},
                                     {"target", t.target},
                                     {"scale", t.scale},
                                     {"failed", t.far}});
        if (std::find(quasi_static_violations_.begin(), quasi_static_violations_.end(), stage) ==
            quasi_static_violations_.end())
            quasi_static_violations_.push_back(stage);
        if (t.far) {
            if (far.empty()) far = what;
            continue;
        }
        fmt::print(stderr, "sinterdem: WARNING: {}: the stage did not end quasi-static.\n", what);
    }
    if (!far.empty())
        throw RuntimeFailure(
            fmt::format("{}: the load is not applied; the wall's speed is capped at {} mean particle "
                        "radii per servo time "
                        "(docs/design.md): lower mass_scaling, lengthen the stage, or bring the wall "
                        "closer to the specimen",
                        far, 1e-3));
}

}  // namespace sdem
