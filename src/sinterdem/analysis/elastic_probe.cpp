#include "sinterdem/analysis/elastic_probe.hpp"

#include <cmath>
#include <unordered_map>

#include "sinterdem/analysis/stress.hpp"
#include "sinterdem/core/affine_fit.hpp"
#include "sinterdem/core/deterministic_sum.hpp"
#include "sinterdem/engine/simulation.hpp"

namespace sdem {

namespace {

constexpr double kParallelTolerance = 1e-9;

// Index of a plane wall whose normal is +axis (low) or -axis (high), or -1.
int facing_plane(const std::vector<WallConfig>& walls, const Vec3& axis, double sign) {
    for (std::size_t w = 0; w < walls.size(); ++w)
        if (walls[w].type == WallConfig::Type::Plane &&
            dot(walls[w].normal, axis) * sign > 1.0 - kParallelTolerance)
            return static_cast<int>(w);
    return -1;
}

// The probe's axis and origin: the die's axis at the floor, or the box's lower corner.
struct ProbeFrame {
    Vec3 axis{0, 0, 1}, origin{};
    bool cylinder = false;
};

ProbeFrame probe_frame(const Simulation& sim) {
    ProbeFrame f;
    const auto& walls = sim.walls();
    for (const auto& w : walls)
        if (!w.is_plane()) {
            f.cylinder = true;
            f.axis = w.normal;
            for (const auto& p : walls)
                if (p.is_plane() && dot(p.normal, f.axis) > 1.0 - kParallelTolerance)
                    f.origin = w.point + dot(p.point - w.point, f.axis) * f.axis;
            return f;
        }
    for (int k = 0; k < 3; ++k)
        for (const auto& p : walls) {
            Vec3 e{};
            e[k] = 1.0;
            if (p.is_plane() && dot(p.normal, e) > 1.0 - kParallelTolerance) f.origin[k] = p.point[k];
        }
    return f;
}

// Relaxes SIM with its walls held, from rest: until the unbalanced-force ratio and the kinetic
// over the elastic energy are both below the tolerance. Returns the force ratio it ended with.
double relax(Simulation& sim, double dt, const ElasticProbeOptions& o, std::size_t& steps, bool& converged) {
    double ratio = 0.0;
    sim.stop_particles();
    for (std::size_t k = 1;; ++k) {
        const bool check = k % o.check_every == 0 || k >= o.max_steps;
        sim.advance(dt, check);
        ++steps;
        if (!check) continue;
        const Simulation::ForceBalance fb = sim.force_balance();
        ratio = fb.mean_contact > 0.0 ? fb.mean_net / fb.mean_contact : 0.0;
        const double elastic = sim.elastic_energy();
        const double kinetic = elastic > 0.0 ? sim.kinetic_energy() / elastic : 0.0;
        if (ratio <= o.tolerance && kinetic <= o.tolerance) return ratio;
        if (k >= o.max_steps) {
            converged = false;
            return ratio;
        }
    }
}

struct ProbeState {
    Mat3 stress;
    std::unordered_map<std::int64_t, Vec3> x;
};

ProbeState measure(const Simulation& sim) {
    ProbeState s;
    s.stress = rve_stress_from_contacts(sim).total.symmetric();
    const auto& p = sim.particles();
    s.x.reserve(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) s.x[p.id[i]] = p.x[i];
    return s;
}

// sym(D)/2, D the least-squares gradient of x_plus - x_minus against the reference positions.
Mat3 fitted_strain(const Simulation& ref, const ProbeState& plus, const ProbeState& minus) {
    const auto& p = ref.particles();
    const std::size_t n = p.size();
    const Vec3 x0 = n > 0 ? p.x[0] : Vec3{};
    const AffineFit fit = fit_affine(n, [&](std::size_t i) {
        return AffinePoint{1.0, p.x[i] - x0, plus.x.at(p.id[i]) - minus.x.at(p.id[i])};
    });
    Mat3 e = fit.gradient.symmetric();
    e *= 0.5;
    return e;
}

// Isotropic lambda, mu from one probe: s_z = lambda tr + 2 mu e_z, s_r = 2 lambda tr + 2 mu e_r.
void isotropic_constants(double e_z, double e_r, double s_z, double s_r, double& young, double& poisson) {
    const double tr = e_z + e_r;
    // [tr, 2 e_z; 2 tr, 2 e_r] (lambda, mu) = (s_z, s_r)
    const double det = tr * 2.0 * e_r - 2.0 * e_z * 2.0 * tr;
    const double lambda = (s_z * 2.0 * e_r - 2.0 * e_z * s_r) / det;
    const double mu = (tr * s_r - 2.0 * tr * s_z) / det;
    poisson = lambda / (2.0 * (lambda + mu));
    young = mu * (3.0 * lambda + 2.0 * mu) / (lambda + mu);
}

}  // namespace

std::string elastic_probe_unsupported(const Case& c) {
    for (int k = 0; k < 3; ++k)
        if (c.domain.present && c.domain.periodic[k])
            return "the probe strains the specimen through its walls; a periodic axis has none";
    for (const auto& w : c.walls)
        if (w.type == WallConfig::Type::Cylinder) {
            if (facing_plane(c.walls, w.axis, 1.0) < 0 || facing_plane(c.walls, w.axis, -1.0) < 0)
                return "a cylinder wall needs two plane walls facing each other along its axis";
            return {};
        }
    for (int k = 0; k < 3; ++k) {
        Vec3 e{};
        e[k] = 1.0;
        if (facing_plane(c.walls, e, 1.0) < 0 || facing_plane(c.walls, e, -1.0) < 0)
            return "the walls must be a cylinder with two facing planes along its axis, or three pairs of "
                   "facing planes along x, y and z";
    }
    return {};
}

std::optional<std::size_t> elastic_probe_stage(const Case& c) {
    for (int k = 0; k < 3; ++k)
        if (c.domain.present && c.domain.periodic[k]) return std::nullopt;
    for (std::size_t s = c.stages.size(); s-- > 0;) {
        const StageConfig& st = c.stages[s];
        const auto holds = [&](const WallConfig& w) {
            auto it = st.walls.find(w.name);
            if (it == st.walls.end()) return true;  // fixed
            return it->second.mode != WallControl::Mode::Pressure || it->second.pressure_end != 0.0;
        };
        bool held = false;
        for (std::size_t a = 0; a < c.walls.size() && !held; ++a) {
            if (!holds(c.walls[a])) continue;
            if (c.walls[a].type == WallConfig::Type::Cylinder) held = true;
            for (std::size_t b = a + 1; b < c.walls.size() && !held; ++b)
                held = c.walls[a].type == WallConfig::Type::Plane &&
                       c.walls[b].type == WallConfig::Type::Plane && holds(c.walls[b]) &&
                       dot(c.walls[a].normal, c.walls[b].normal) < -1.0 + kParallelTolerance;
        }
        if (held) return s;
    }
    return std::nullopt;
}

ElasticProbeResult elastic_probe(const Simulation& sim, double dt, const ElasticProbeOptions& o) {
    ElasticProbeResult r;
    // The copies share SIM's sintering parameters (a copied Simulation points into the case of the
    // one it was copied from), so they live only inside this call.
    Simulation ref = sim;
    ref.hold_walls();
    ref.set_local_damping(std::max(o.local_damping, sim.config().simulation.local_damping));
    const auto ended = [&](double ratio) { r.worst_unbalanced = std::max(r.worst_unbalanced, ratio); };
    ended(relax(ref, dt, o, r.steps, r.converged));
    const ProbeState reference = measure(ref);
    r.stress_reference = reference.stress;
    const ProbeFrame f = probe_frame(ref);
    const Mat3 axial = outer(f.axis, f.axis);
    Mat3 lateral;
    for (int k = 0; k < 3; ++k) lateral.m[k][k] = 1.0;
    lateral += outer(-1.0 * f.axis, f.axis);

    const auto probe = [&](const Mat3& direction, Mat3& d_eps, Mat3& d_sigma) {
        ProbeState at[2];
        for (int side = 0; side < 2; ++side) {
            Mat3 g = direction;
            g *= side == 0 ? o.strain : -o.strain;
            std::unique_ptr<Simulation> s;
            if (o.strained_copy) {
                s = o.strained_copy(ref, g, f.origin);
            } else {
                s = std::make_unique<Simulation>(ref);
                s->strain_affinely(g, f.origin);
            }
            ended(relax(*s, dt, o, r.steps, r.converged));
            at[side] = measure(*s);
        }
        d_eps = fitted_strain(ref, at[0], at[1]);
        d_sigma = at[0].stress;
        Mat3 minus = at[1].stress;
        minus *= -1.0;
        d_sigma += minus;
        d_sigma *= 0.5;
    };
    probe(axial, r.strain_axial, r.stress_axial);
    probe(lateral, r.strain_lateral, r.stress_lateral);

    // Least squares over the four equations (class comment) for u = (S, C13, C33).
    double ata[3][3] = {}, atb[3] = {};
    const auto add_row = [&](double a0, double a1, double a2, double b) {
        const double row[3] = {a0, a1, a2};
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) ata[i][j] += row[i] * row[j];
            atb[i] += row[i] * b;
        }
    };
    const Mat3* strains[2] = {&r.strain_axial, &r.strain_lateral};
    const Mat3* stresses[2] = {&r.stress_axial, &r.stress_lateral};
    double ez[2], er[2], sz[2], sr[2];
    for (int p = 0; p < 2; ++p) {
        ez[p] = dot(f.axis, *strains[p] * f.axis);
        er[p] = strains[p]->trace() - ez[p];
        sz[p] = dot(f.axis, *stresses[p] * f.axis);
        sr[p] = stresses[p]->trace() - sz[p];
        add_row(0.0, er[p], ez[p], sz[p]);
        add_row(er[p], 2.0 * ez[p], 0.0, sr[p]);
    }
    Mat3 m;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) m.m[i][j] = ata[i][j];
    const Vec3 u = inverse_or_zero(m, 0.0) * Vec3{atb[0], atb[1], atb[2]};
    r.c11_plus_c12 = u[0];
    r.c13 = u[1];
    r.c33 = u[2];
    uniaxial_constants(r.c11_plus_c12, r.c13, r.c33, r.young_modulus, r.poisson_ratio);
    r.isotropy = r.c11_plus_c12 / (r.c33 + r.c13);
    isotropic_constants(ez[0], er[0], sz[0], sr[0], r.young_axial_isotropic, r.poisson_axial_isotropic);
    isotropic_constants(ez[1], er[1], sz[1], sr[1], r.young_lateral_isotropic, r.poisson_lateral_isotropic);
    return r;
}

}  // namespace sdem
