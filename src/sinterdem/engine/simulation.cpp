#include "sinterdem/engine/simulation.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <thread>

#include <omp.h>

#include "sinterdem/core/parallel.hpp"
#include <cmath>
#include <limits>
#include <numeric>

#include <fmt/format.h>

#include "sinterdem/contact/frictional_batch.hpp"
#include "sinterdem/contact/hertz_mindlin.hpp"
#include "sinterdem/contact/restitution.hpp"
#include "sinterdem/contact/sintering.hpp"
#include "sinterdem/core/constants.hpp"
#include "sinterdem/core/deterministic_sum.hpp"
#include "sinterdem/core/error.hpp"
#include "sinterdem/engine/frictional_sweep.hpp"
#include "sinterdem/engine/local_damping.hpp"

namespace sdem {

namespace {

// Servo of pressure-controlled walls (update_servos), proportional-integral on the force error e,
// in physical time: with T the servo's time (servo_time_, below),
//   v = e / max(K T / kServoGain, C / kServoDampedGain) + I,
//   dI/dt = min(kServoIntegralGain (1 + rho), kServoIntegralMax) e / (K T^2),
// never faster than kServoMaxStep mean particle radii per T; K and C are the sums of the normal
// stiffnesses and damping coefficients of the wall's contacts, rho = C / (K T). T is the
// automatic step at time_step_safety kServoTimeFraction (TimeStepBounds::automatic of the current
// contacts and masses, refreshed every kServoRefresh steps): a time of the packing's dynamics,
// set by its stiffness and (scaled) masses and not by the step the run takes. With the default
// time_step_safety (0.2) and the automatic step T is the step, and the law is the per-step law
// the servo was tuned with; a given time_step, a smaller safety or more mass scaling no longer
// make the wall slower or faster in physical time.
// Within a time T the force answers a wall speed v by K T v through the springs and at once by
// C v through the dampers, so the proportional part closes at most 0.05 of the error per T
// through the springs and 0.5 through the dampers (the latter also per step: the dampers answer
// within the step, whatever its length). With the masses of a quasi-static run scaled up, rho is
// 20-30: a proportional part on K alone then answered more than the whole error per step through
// the dampers, and the punch chattered (it lost and regained contact every other step). The
// dampers carry nothing in steady motion, so the integral, which takes up the creep rate of a
// sintering specimen (and its thermal contraction in cooling) so that the wall follows it without
// a lagging pressure, is scaled by K; its gain grows with rho because the dampers also carry its
// change. On the model F = K x + C dx/dt the loop is e'' + 2 zeta w e' + w^2 e = 0 with
// (w T)^2 = beta and 2 zeta w T = a + rho beta (a the proportional gain per T): zeta = 2 at
// rho = 0, 0.95 at rho = 25 (docs/design.md, "Pressure servo"). A step dt up to the stability
// limit (at most 5 T) keeps every gain per step below 0.25.
constexpr double kServoGain = 0.05;
constexpr double kServoDampedGain = 0.5;
constexpr double kServoIntegralGain = kServoGain * kServoGain / 16.0;
constexpr double kServoIntegralMax = 4e-3;
constexpr double kServoMaxStep = 1e-3;
constexpr double kServoTimeFraction = 0.2;
constexpr std::uint64_t kServoRefresh = 100;

// a[k * width + w] = a_before[order[k] * width + w], w < width (1 for the particle arrays, the
// number of walls for the dense particle x wall arrays), through a scratch array of the same type
// that keeps the old one for the next array: no allocation and no zero-fill from one build to the
// next (both were about half of the reordering, serial).
template <class T>
void permute(std::vector<T>& a, const std::vector<std::uint32_t>& order, std::vector<T>& scratch,
             std::size_t width = 1) {
    if (width == 0) return;
    const std::size_t n = order.size();
    scratch.resize(a.size());
    T* const b = scratch.data();
    const T* const from = a.data();
    const std::uint32_t* const o = order.data();
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
    for (std::size_t k = 0; k < n; ++k)
        for (std::size_t w = 0; w < width; ++w) b[k * width + w] = from[std::size_t(o[k]) * width + w];
    a.swap(scratch);
}

PairParameters make_params(const MaterialConfig& a, const MaterialConfig& b, const InteractionConfig& ic) {
    PairParameters p;
    p.e_star = effective_young_modulus(a.young_modulus, a.poisson_ratio, b.young_modulus, b.poisson_ratio);
    p.g_star = effective_shear_modulus(a.young_modulus, a.poisson_ratio, b.young_modulus, b.poisson_ratio);
    p.friction = ic.friction;
    p.damping_ratio = ic.damping_ratio ? *ic.damping_ratio : damping_ratio_from_restitution(*ic.restitution);
    return p;
}

const InteractionConfig* find_interaction(const Case& c, const std::string& a, const std::string& b) {
    for (const auto& ic : c.interactions)
        if ((ic.material_a == a && ic.material_b == b) || (ic.material_a == b && ic.material_b == a)) return &ic;
    return nullptr;
}

}  // namespace

const PairList& Simulation::pairs() const {
    if (transpose_stale_) {
        transpose_pair_list(pairs_);
        transpose_stale_ = false;
    }
    return pairs_;
}

int Simulation::neck_count() const {
    std::size_t c = 0;
    for (auto s : pc_.state) c += s != kFrictional;
    return static_cast<int>(c);
}

Simulation::Simulation(const Case& c) : case_(c) {
    const auto& all_mats = case_.materials;
    // The materials in use, in the case's order (slot_material_); a particle's material is its slot.
    std::vector<int> slot_of(all_mats.size(), -1);
    {
        std::vector<std::uint8_t> in_use(all_mats.size(), 0);
        for (const auto& r : case_.particles.records) in_use[static_cast<std::size_t>(case_.material_index(r.material))] = 1;
        for (const auto& wc : case_.walls) in_use[static_cast<std::size_t>(case_.material_index(wc.material))] = 1;
        for (std::size_t k = 0; k < all_mats.size(); ++k)
            if (in_use[k]) {
                slot_of[k] = static_cast<int>(slot_material_.size());
                slot_material_.push_back(static_cast<int>(k));
            }
    }
    std::vector<MaterialConfig> mats;
    for (int k : slot_material_) mats.push_back(all_mats[static_cast<std::size_t>(k)]);
    nm_ = static_cast<int>(mats.size());
    for (const auto& m : mats) {
        alpha_.push_back(m.thermal_expansion);
        t_ref_.push_back(m.reference_temperature);
    }
    gravity_ = case_.simulation.gravity;

    // Pair parameters for every pair of materials that has an [[interaction]].
    pair_params_.assign(std::size_t(nm_) * nm_, PairParameters{});
    sintering_.assign(std::size_t(nm_) * nm_, nullptr);
    sintering_active_.assign(std::size_t(nm_) * nm_, 0);
    d_eff_.assign(std::size_t(nm_) * nm_, 0.0);
    activation_.assign(std::size_t(nm_) * nm_, 0.0);
    neck_constants_.assign(std::size_t(nm_) * nm_, NeckConstants{});
    for (int a = 0; a < nm_; ++a)
        for (int b = 0; b < nm_; ++b)
            if (const auto* ic = find_interaction(case_, mats[a].name, mats[b].name)) {
                pair_params_[std::size_t(a) * nm_ + b] = make_params(mats[a], mats[b], *ic);
                if (ic->sintering) {
                    sintering_[std::size_t(a) * nm_ + b] = &*ic->sintering;
                    neck_constants_[std::size_t(a) * nm_ + b] = make_neck_constants(*ic->sintering, 0.0, 0.0);
                }
            }
    // The most damped interaction of each material (with particles or walls): the Rayleigh bound of
    // the automatic step takes its damped fraction before any contact has formed.
    zeta_of_material_.assign(std::size_t(nm_), 0.0);
    for (const auto& ic : case_.interactions) {
        const double z = ic.damping_ratio ? *ic.damping_ratio : damping_ratio_from_restitution(*ic.restitution);
        for (const std::string* name : {&ic.material_a, &ic.material_b})
            for (int a = 0; a < nm_; ++a)
                if (mats[a].name == *name) zeta_of_material_[a] = std::max(zeta_of_material_[a], z);
    }
    for (const PairParameters& q : pair_params_) {
        const PairParameters& first = pair_params_[0];
        uniform_pair_params_ = uniform_pair_params_ && q.e_star == first.e_star && q.g_star == first.g_star &&
                               q.friction == first.friction && q.damping_ratio == first.damping_ratio;
    }

    // Periodic box.
    if (case_.domain.present) {
        box_.lo = case_.domain.min;
        box_.hi = case_.domain.max;
        box_.periodic = case_.domain.periodic;
    }
    const auto sh = box_.shifts();
    shifts_.assign(sh.begin(), sh.end());

    // Particles.
    const auto& recs = case_.particles.records;
    const std::size_t n = recs.size();
    p_.id.resize(n);
    p_.material.resize(n);
    p_.x.resize(n);
    p_.v.resize(n);
    p_.w.resize(n);
    p_.f.assign(n, Vec3{});
    p_.t.assign(n, Vec3{});
    p_.v_contact.resize(n);
    p_.w_contact.resize(n);
    p_.radius.resize(n);
    p_.radius0.resize(n);
    p_.mass.resize(n);
    p_.inv_mass.resize(n);
    p_.inv_inertia.resize(n);
    force_rows_.resize(n);
    kin_.resize(n);
    double mean_radius = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const auto& r = recs[i];
        const int m = case_.material_index(r.material);
        p_.id[i] = r.id;
        p_.material[i] = slot_of[static_cast<std::size_t>(m)];
        p_.x[i] = r.position;
        p_.v[i] = p_.v_contact[i] = r.velocity;
        p_.w[i] = p_.w_contact[i] = r.angular_velocity;
        p_.radius0[i] = r.radius;
        p_.mass[i] = all_mats[m].density * 4.0 / 3.0 * kPi * r.radius * r.radius * r.radius;
        max_radius0_ = std::max(max_radius0_, r.radius);
        mean_radius += r.radius;
    }
    if (n > 0) mean_radius /= static_cast<double>(n);
    choose_mass_scaling();
    skin_ = case_.simulation.neighbor_skin ? *case_.simulation.neighbor_skin : 0.15 * mean_radius;
    if (n > 0 && !(skin_ > 0.0)) skin_ = 1e-9;

    // Walls.
    for (const auto& wc : case_.walls) {
        Wall w;
        w.type = wc.type;
        w.name = wc.name;
        w.point = wc.point;
        w.normal = wc.type == WallConfig::Type::Plane ? wc.normal : wc.axis;
        w.mechanical_radius = w.radius = wc.radius;
        w.thermal_expansion = wc.thermal_expansion.value_or(0.0);
        w.material = case_.material_index(wc.material);
        w.reference_temperature = all_mats[w.material].reference_temperature;
        w.area = wc.area.value_or(0.0);
        walls_.push_back(w);
    }
    const std::size_t nw = walls_.size();
    wall_params_.assign(std::size_t(nm_) * nw, PairParameters{});
    for (int a = 0; a < nm_; ++a)
        for (std::size_t w = 0; w < nw; ++w)
            if (const auto* ic = find_interaction(case_, mats[a].name, all_mats[walls_[w].material].name))
                wall_params_[std::size_t(a) * nw + w] = make_params(mats[a], all_mats[walls_[w].material], *ic);
    wc_.tangential.assign(n * nw, Vec3{});
    wc_.force.assign(n * nw, Vec3{});
    wc_.normal_elastic.assign(n * nw, 0.0);
    wc_.lever.assign(n * nw, 0.0);
    wc_.normal.assign(n * nw, Vec3{});
    wc_.touching.assign(n * nw, 0);

    if (!case_.stages.empty()) begin_stage(0, 0.0);
    update_temperature();
    rebuild();
    compute_forces();
}

std::int64_t Simulation::index_of(std::int64_t id) const {
    // Rebuilt on demand: every neighbour build reorders the particles.
    if (index_stale_) {
        index_of_id_.clear();
        index_of_id_.reserve(p_.size());
        for (std::size_t i = 0; i < p_.size(); ++i) index_of_id_[p_.id[i]] = static_cast<std::uint32_t>(i);
        index_stale_ = false;
    }
    auto it = index_of_id_.find(id);
    return it == index_of_id_.end() ? -1 : static_cast<std::int64_t>(it->second);
}

void Simulation::begin_stage(std::size_t k, double t0) {
    stage_ = k;
    stage_t0_ = t0;
    const StageConfig& s = case_.stages[k];
    for (auto& w : walls_) {
        auto it = s.walls.find(w.name);
        w.control = it == s.walls.end() ? WallControl{} : it->second;
        w.velocity = Vec3{};
        w.radial_velocity = 0.0;
        // A servo that goes on into the next stage keeps its integral (the creep rate it follows).
        if (w.control.mode != WallControl::Mode::Pressure) w.servo_integral = w.servo_stiffness = w.servo_damping = 0.0;
        if (w.control.mode == WallControl::Mode::Velocity) {
            w.velocity = w.control.velocity;
            w.radial_velocity = w.control.radial_velocity;
        }
        // pressure = ["current", end]: the ramp starts from the reaction of the last force
        // evaluation, so releasing a fixed wall does not step its load (the servo gets a moving
        // target from what it holds). A checkpoint keeps the value taken here.
        if (w.control.mode == WallControl::Mode::Pressure && w.control.pressure_from_current) {
            const double area = wall_pressure_area(w);
            w.control.pressure_start = area > 0.0 ? w.normal_force / area : 0.0;
        }
    }
}

void Simulation::hold_walls() {
    for (auto& w : walls_) {
        w.control = WallControl{};
        w.velocity = Vec3{};
        w.radial_velocity = 0.0;
        w.servo_integral = w.servo_stiffness = w.servo_damping = 0.0;
    }
}

void Simulation::stop_particles() {
    for (std::size_t i = 0; i < p_.size(); ++i)
        p_.v[i] = p_.w[i] = p_.v_contact[i] = p_.w_contact[i] = Vec3{};
    kin_fresh_ = false;
    contact_velocities_in_rows_ = false;
}

void Simulation::strain_affinely(const Mat3& g, const Vec3& origin) {
    // The shear springs are incremental (they integrate v_t dt), so a jump of the positions would
    // leave them where they were: each touching pair's history takes the tangential part of the
    // relative displacement sym(G) L the same motion made slowly gives (the spin of G is a rigid
    // rotation of the pair, which loads no spring).
    const Mat3 sym = g.symmetric();
    for (std::size_t k = 0; k < pairs_.size(); ++k) {
        if (!pc_.touching[k]) continue;
        const std::uint32_t i = pairs_.owner[k], j = pairs_.partner[k];
        const Vec3 l = p_.x[j] + shifts_[pairs_.image[k]] - p_.x[i];
        const double dist = norm(l);
        const Vec3 n = (1.0 / dist) * l;
        const Vec3 du = sym * l;
        const Vec3 du_t = du - dot(du, n) * n;
        if (pc_.state[k] == kFrictional) {
            pc_.tangential[k] += du_t;  // the Mindlin displacement
            continue;
        }
        const std::size_t pair = std::size_t(p_.material[i]) * nm_ + p_.material[j];
        const double rsum = p_.radius[i] + p_.radius[j];
        const double k_t = neck_tangential_stiffness(
            sintering_[pair]->neck_elasticity, pair_params_[pair].g_star, p_.radius[i] * p_.radius[j] / rsum,
            pc_.neck_radius[k] * rsum, rsum - dist - pc_.viscous_overlap[k] * rsum);
        pc_.tangential[k] += k_t * du_t;  // the shear force
    }
    for (std::size_t i = 0; i < p_.size(); ++i) p_.x[i] += g * (p_.x[i] - origin);
    kin_fresh_ = false;
    for (auto& w : walls_) {
        if (w.is_plane()) {
            // The plane moves with the point of it nearest the origin; G may not turn it.
            const Vec3 foot = origin + dot(w.point - origin, w.normal) * w.normal;
            w.point += dot(g * (foot - origin), w.normal) * w.normal;
        } else {
            // The radial stretch: G's component along a radial direction (isotropic about the axis).
            const Vec3 a = w.normal;
            const Vec3 e = std::abs(a.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
            const Vec3 r1 = (1.0 / norm(e - dot(e, a) * a)) * (e - dot(e, a) * a);
            const double stretch = dot(r1, g * r1);
            w.radius *= 1.0 + stretch;
            w.mechanical_radius *= 1.0 + stretch;
        }
    }
}

double Simulation::stage_fraction() const {
    const double d = case_.stages[stage_].duration;
    return std::clamp((time_ - stage_t0_) / d, 0.0, 1.0);
}

bool Simulation::update_temperature() {
    if (case_.stages.empty()) return false;
    const StageConfig& s = case_.stages[stage_];
    temperature_ = s.temperature_start + (s.temperature_end - s.temperature_start) * stage_fraction();
    // A cylinder's radius also moves with its servo or prescribed radial velocity: every step.
    for (auto& w : walls_)
        if (!w.is_plane())
            w.radius = w.mechanical_radius * (1.0 + w.thermal_expansion * (temperature_ - w.reference_temperature));
    // Radii, masses, inertias and the sintering kinetics change only with the temperature.
    if (temperature_ == applied_temperature_) return false;
    applied_temperature_ = temperature_;
    // The temperature is uniform, so "both partners hotter than the onset" is T > onset. Above it
    // the kinetics and the driving force rise with the activation s(T) (docs/sintering.md).
    for (std::size_t k = 0; k < sintering_.size(); ++k) {
        const SinteringConfig* sc = sintering_[k];
        sintering_active_[k] = sc && temperature_ > sc->onset_temperature;
        activation_[k] = sc ? activation_fraction(*sc, temperature_) : 0.0;
        d_eff_[k] = sc && activation_[k] > 0.0 ? activation_[k] * effective_diffusion(*sc, temperature_) : 0.0;
    }
    const std::size_t n = p_.size();
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
    for (std::size_t i = 0; i < n; ++i) {
        const int m = p_.material[i];
        const double r = growth_ * p_.radius0[i] * (1.0 + alpha_[m] * (temperature_ - t_ref_[m]));
        const double scale = p_.mass_scale[i];
        p_.radius[i] = r;
        p_.inv_mass[i] = 1.0 / (scale * p_.mass[i]);
        p_.inv_inertia[i] = 1.0 / (scale * 0.4 * p_.mass[i] * r * r);
    }
    return true;
}

// Mass scaling. A number scales every particle alike. "auto" gives every particle the factor that
// makes its Rayleigh step (times time_step_safety) equal the target step: the given time_step, or
// else the total duration / kAutoSteps (and at most a stage / kAutoStepsPerStage). Small particles,
// which set the step, get the largest factor; large ones less, so they stay closer to their true
// inertia. In a quasi-static process masses only set how fast the packing follows its loads; the
// history's kinetic/elastic energy and unbalanced-force ratios show that it does (docs/sintering.md).
void Simulation::choose_mass_scaling() {
    constexpr double kAutoSteps = 2.0e5, kAutoStepsPerStage = 2.0e3;
    const std::size_t n = p_.size();
    p_.mass_scale.assign(n, 1.0);
    if (case_.simulation.mass_scaling) {
        mass_scaling_ = mass_scaling_min_ = *case_.simulation.mass_scaling;
        std::fill(p_.mass_scale.begin(), p_.mass_scale.end(), mass_scaling_);
        return;
    }
    double target = 0.0;
    if (case_.simulation.time_step) {
        target = *case_.simulation.time_step;
    } else {
        double total = 0.0, shortest = std::numeric_limits<double>::infinity();
        for (const auto& st : case_.stages) {
            total += st.duration;
            shortest = std::min(shortest, st.duration);
        }
        target = std::min(total / kAutoSteps, shortest / kAutoStepsPerStage);
    }
    auto_target_step_ = target;
    for (std::size_t i = 0; i < n; ++i) p_.mass_scale[i] = rayleigh_mass_scale(i);
    note_mass_scaling_range();
}

double Simulation::rayleigh_mass_scale(std::size_t i) const {
    const MaterialConfig& m = particle_material(i);
    const double g = m.young_modulus / (2.0 * (1.0 + m.poisson_ratio));
    const double rayleigh = kPi * p_.radius0[i] * std::sqrt(m.density / g) / (0.1631 * m.poisson_ratio + 0.8766);
    const double ratio = auto_target_step_ / (std::min(case_.simulation.time_step_safety,
                                                       kDampedStepFraction * damped_step_ratio(zeta_of_material_[p_.material[i]])) *
                                              rayleigh);
    return std::max(1.0, ratio * ratio);
}

void Simulation::note_mass_scaling_range() {
    mass_scaling_ = 1.0;
    mass_scaling_min_ = std::numeric_limits<double>::infinity();
    for (double f : p_.mass_scale) {
        mass_scaling_ = std::max(mass_scaling_, f);
        mass_scaling_min_ = std::min(mass_scaling_min_, f);
    }
    if (p_.mass_scale.empty()) mass_scaling_min_ = 1.0;
}

// Contacts stiffen under load and as necks grow (the disc springs 2 E* a and 8 G* a of a grown
// neck are far stiffer than a fresh Hertz contact), which would shrink the stable step many times over in a
// hot-pressing run. "auto" therefore follows the stiffness: every particle gets the larger of its Rayleigh
// factor and the factor that puts its own Gershgorin frequency (translation and rotation, the bound of
// time_step_bounds) at the target step, so every particle keeps the same number of steps per
// oscillation whatever the load. Velocities are kept: the change of inertia is a quasi-static one.
void Simulation::adapt_mass_scaling() {
    if (case_.simulation.mass_scaling || p_.size() == 0) return;
    std::vector<double> kn, kt, zeta;
    contact_stiffness_sums(kn, kt, &zeta);
    // omega_i = 2 safety / target  <=>  m_i s_i >= K_i target^2 / (2 safety^2). The damped step
    // of time_step_bounds is rho 2 / omega_i, rho = 1 / (sqrt(1 + 4 zeta_i^2) + 2 zeta_i); the
    // automatic step takes kDampedStepFraction of it, which is below safety x 2 / omega_i when
    // fraction rho < safety: then the factor is (safety / (fraction rho))^2 times the undamped one.
    const double safety = case_.simulation.time_step_safety;
    const double c = auto_target_step_ * auto_target_step_ / (2.0 * safety * safety);
    const std::size_t n = p_.size();
    for (std::size_t i = 0; i < n; ++i) {
        const double r = p_.radius[i];
        const double m = p_.mass[i];
        const double rho = damped_step_ratio(zeta[i]);
        const double q = std::max(1.0, safety / (kDampedStepFraction * rho));
        const double translation = c * (kn[i] + kt[i]) / m * q * q;
        const double rotation = c * kt[i] * r * r / (0.4 * m * r * r) * q * q;
        const double f = std::max({rayleigh_mass_scale(i), translation, rotation});
        p_.mass_scale[i] = f;
        p_.inv_mass[i] = 1.0 / (f * m);
        p_.inv_inertia[i] = 1.0 / (f * 0.4 * m * r * r);
    }
    note_mass_scaling_range();
}

double Simulation::elastic_energy() const {
    // Hertz: E = 2/5 F_e u_e for a spring F = K u^{3/2}, on u for frictional contacts and walls.
    // Necks and bonds: the integral of their normal spring on x = u - u_v (2/5 F x for Hertz,
    // 1/2 F x for the disc), plus their shear spring's |F_t|^2 / (2 k_t).
    const std::size_t n = p_.size(), nw = walls_.size();
    return deterministic_sum<double>(n, [&](std::size_t i) {
        double e = 0.0;
        for (std::uint32_t k = pairs_.begin[i]; k < pairs_.begin[i + 1]; ++k) {
            if (!pc_.touching[k]) continue;
            const std::uint32_t j = pairs_.partner[k];
            const double rsum = p_.radius[i] + p_.radius[j];
            const double u = rsum - norm(p_.x[j] + shifts_[pairs_.image[k]] - p_.x[i]);
            if (pc_.state[k] == kFrictional) {
                e += 0.4 * std::abs(pc_.normal_elastic[k] * u);
                continue;
            }
            const std::size_t pair = std::size_t(p_.material[i]) * nm_ + p_.material[j];
            const NeckElasticity model = sintering_[pair]->neck_elasticity;
            const PairParameters& pp = pair_params_[pair];
            const double r_star = p_.radius[i] * p_.radius[j] / rsum;
            const double a = pc_.neck_radius[k] * rsum, x = u - pc_.viscous_overlap[k] * rsum;
            e += neck_normal_energy(model, pp.e_star, r_star, a, x) +
                 shear_spring_energy(neck_tangential_stiffness(model, pp.g_star, r_star, a, x),
                                     pc_.tangential[k]);
        }
        for (std::size_t w = 0; w < nw; ++w) {
            const std::size_t c = i * nw + w;
            if (wc_.touching[c]) e += 0.4 * wc_.normal_elastic[c] * (p_.radius[i] - wc_.lever[c]);
        }
        return e;
    });
}

Simulation::ForceBalance Simulation::force_balance() const {
    struct Acc {
        double net = 0.0, contact = 0.0;
        std::size_t contacts = 0;
        Acc& operator+=(const Acc& o) {
            net += o.net;
            contact += o.contact;
            contacts += o.contacts;
            return *this;
        }
    };
    const std::size_t n = p_.size(), nw = walls_.size();
    const Vec3 g = gravity_;
    const Acc a = deterministic_sum<Acc>(n, [&](std::size_t i) {
        Acc r;
        r.net = norm(p_.f[i] - p_.mass[i] * g);
        for (std::uint32_t k = pairs_.begin[i]; k < pairs_.begin[i + 1]; ++k)
            if (pc_.touching[k]) {
                r.contact += norm(pc_.force[k]);
                ++r.contacts;
            }
        for (std::size_t w = 0; w < nw; ++w)
            if (wc_.touching[i * nw + w]) {
                r.contact += norm(wc_.force[i * nw + w]);
                ++r.contacts;
            }
        return r;
    });
    ForceBalance b;
    if (n > 0) b.mean_net = a.net / static_cast<double>(n);
    if (a.contacts > 0) b.mean_contact = a.contact / static_cast<double>(a.contacts);
    return b;
}

void Simulation::set_radius_growth(double g) {
    growth_ = g;
    applied_temperature_ = -1.0;  // recompute the radii
    update_temperature();
    growth_since_build_ = -1.0;
}

double Simulation::max_radius_growth() const {
    const std::size_t n = p_.size();
    double max_dr = 0.0;
#pragma omp parallel for schedule(static) reduction(max : max_dr) if (n >= kParallelMin)
    for (std::size_t i = 0; i < n; ++i) max_dr = std::max(max_dr, p_.radius[i] - p_.radius_at_build[i]);
    return max_dr;
}

void Simulation::sync_contact_velocities() {
    if (!contact_velocities_in_rows_) return;
    const std::size_t n = p_.size();
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
    for (std::size_t i = 0; i < n; ++i) {
        p_.v_contact[i] = kin_[i].velocity();
        p_.w_contact[i] = kin_[i].angular_velocity();
    }
    contact_velocities_in_rows_ = false;
}

void Simulation::rebuild() {
    sync_contact_velocities();  // the rows are rebuilt from the arrays after the reordering
    const std::size_t n = p_.size(), nw = walls_.size();
    const bool parallel = n >= kParallelMin;
#pragma omp parallel for schedule(static) if (parallel)
    for (std::size_t i = 0; i < n; ++i) box_.wrap(p_.x[i]);

    double max_r = 0.0;
    for (double r : p_.radius) max_r = std::max(max_r, r);
    grid_ = make_grid(box_, p_.x, 2.0 * max_r + skin_);
    const std::vector<std::uint32_t> order = sort_by_cell(grid_, p_.x);

    permute(p_.id, order, reorder_.i64);
    permute(p_.material, order, reorder_.i32);
    permute(p_.x, order, reorder_.vec3);
    permute(p_.v, order, reorder_.vec3);
    permute(p_.w, order, reorder_.vec3);
    permute(p_.v_contact, order, reorder_.vec3);
    permute(p_.w_contact, order, reorder_.vec3);
    permute(p_.f, order, reorder_.vec3);
    permute(p_.t, order, reorder_.vec3);
    permute(p_.radius, order, reorder_.real);
    permute(p_.radius0, order, reorder_.real);
    permute(p_.mass, order, reorder_.real);
    permute(p_.mass_scale, order, reorder_.real);
    permute(p_.inv_mass, order, reorder_.real);
    permute(p_.inv_inertia, order, reorder_.real);
    permute(wc_.tangential, order, reorder_.vec3_rows, nw);
    permute(wc_.force, order, reorder_.vec3_rows, nw);
    permute(wc_.normal_elastic, order, reorder_.real_rows, nw);
    permute(wc_.lever, order, reorder_.real_rows, nw);
    permute(wc_.normal, order, reorder_.vec3_rows, nw);
    permute(wc_.touching, order, reorder_.byte_rows, nw);

    // The old list and its contacts stay until their history is carried over; the arrays of the
    // list before are reused, so only their growth is zero-filled.
    std::swap(pairs_, pairs_before_);
    std::swap(pc_, pc_before_);
    build_pair_list(grid_, box_, p_.x, p_.radius, skin_, pairs_);
    transpose_stale_ = true;
    const std::size_t m = pairs_.size();
    pc_.size_to(m);
    torque_late_.resize(m);

    // Every new pair starts fresh, unless the pair touched or had sintered in the old list: then
    // its history (the History fields of kPairFields) comes along, flipped as declared when the
    // pair's order swaps, so that "j relative to i" holds for the new lower index. The old list
    // holds a pair at its lower old index.
    const PairList& old = pairs_before_;
    const PairContacts& oc = pc_before_;
    const bool have_old = old.begin.size() == n + 1;
#pragma omp parallel for schedule(static) if (parallel)
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t a = order[i];
        for (std::uint32_t k = pairs_.begin[i]; k < pairs_.begin[i + 1]; ++k) {
            const std::uint32_t b = order[pairs_.partner[k]];
            const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
            std::uint32_t q = have_old ? old.begin[lo] : 0;
            const std::uint32_t q_end = have_old ? old.begin[lo + 1] : 0;
            while (q < q_end && !(old.partner[q] == hi && (oc.touching[q] || oc.state[q] != kFrictional))) ++q;
            const bool carried = q < q_end, swapped = !(a < b);
            for_each_pair_field(pc_, [&](const auto& field, auto& array) {
                using T = typename std::decay_t<decltype(array)>::value_type;
                if (!carried || field.role == PairRole::Output) {
                    array[k] = T{};
                } else if (field.role == PairRole::Touching) {
                    array[k] = T{1};
                } else {
                    const T& was = (oc.*field.member)[q];
                    if constexpr (std::is_same_v<T, Vec3>) {
                        array[k] = swapped && field.swap == OnSwap::Negate ? -was : was;
                    } else {
                        array[k] = swapped && field.swap == OnSwap::Negate ? T(-was) : was;
                    }
                }
            });
        }
    }

    p_.x_at_build = p_.x;
    p_.radius_at_build = p_.radius;
    growth_since_build_ = 0.0;
    index_stale_ = true;
    kin_fresh_ = false;
    ++builds_;
}

void Simulation::advance(double dt, bool keep_pair_forces) {
    const std::size_t n = p_.size();
    last_dt_ = dt;
    // The servo's time follows the contacts as the automatic step does (every kServoRefresh steps).
    if (steps_ % kServoRefresh == 0 || !(servo_time_ > 0.0))
        for (const Wall& w : walls_)
            if (w.control.mode == WallControl::Mode::Pressure) {
                refresh_servo_time();
                break;
            }
    const double h = 0.5 * dt;
    const double alpha = case_.simulation.local_damping;
    // Half kick and drift; the same loop measures how far the particles went since the last
    // neighbour build (needs_rebuild, without a pass of its own). Radii change only with the
    // temperature, so their growth since the build is measured again only after a change.
    const bool measure_growth = growth_since_build_ < 0.0;
    double max_d2 = 0.0, max_dr = measure_growth ? 0.0 : growth_since_build_;
    // The vector sweep's rows of the particles are written here too, while their values are at
    // hand; a rebuild (which reorders the particles) or new radii before the forces make the
    // force pass write them again.
    const bool pack = frictional_sweep_available();
    KinematicRow* const kin = kin_.data();
#pragma omp parallel for schedule(static) reduction(max : max_d2, max_dr) if (n >= kParallelMin)
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3 dv = (h * p_.inv_mass[i]) * damped(p_.f[i], p_.v[i], alpha);
        const Vec3 dw = (h * p_.inv_inertia[i]) * damped(p_.t[i], p_.w[i], alpha);
        const Vec3 vi = p_.v[i] + dv, wi = p_.w[i] + dw;
        const Vec3 xi = p_.x[i] + dt * vi;
        p_.v[i] = vi;
        p_.w[i] = wi;
        p_.x[i] = xi;
        // The velocities at the contact time go into the rows alone where the sweep reads them
        // (a force pass that needs them as arrays copies them over: sync_contact_velocities).
        if (pack) {
            kin[i] = kinematic_row(xi, p_.radius[i], vi + dv, p_.inv_mass[i], wi + dw);
        } else {
            p_.v_contact[i] = vi + dv;
            p_.w_contact[i] = wi + dw;
        }
        max_d2 = std::max(max_d2, norm2(xi - p_.x_at_build[i]));
        if (measure_growth) max_dr = std::max(max_dr, p_.radius[i] - p_.radius_at_build[i]);
    }
    kin_fresh_ = pack;
    contact_velocities_in_rows_ = pack;
    growth_since_build_ = max_dr;
    for (auto& w : walls_) {
        w.point += dt * w.velocity;
        if (!w.is_plane()) w.mechanical_radius += dt * w.radial_velocity;
    }
    time_ += dt;
    // New radii (a temperature step) are measured again.
    if (update_temperature()) {
        growth_since_build_ = max_dr = max_radius_growth();
        kin_fresh_ = false;
    }
    // The usual test (a particle moved or grew by half the skin) only prompts the exact one, which
    // looks at the pairs of the fast particles (pair_list_may_miss_contact).
    if (std::sqrt(max_d2) + max_dr > 0.5 * skin_ &&
        pair_list_may_miss_contact(grid_, box_, p_.x_at_build, p_.radius_at_build, p_.x, std::max(max_dr, 0.0), skin_,
                                   moved_))
        rebuild();
    // The second half kick rides on the last pass of the forces. The guard against non-finite
    // values rides on it too: a finite velocity times 0 is 0, inf or NaN times 0 is NaN, so the
    // sum it returns is exactly 0, in any order and for any number of threads, unless a velocity
    // is not finite (or so large that the sum of its components overflows). A non-finite force or
    // torque makes the velocity non-finite, and positions change only by dt v, so v and w cover
    // the whole state. It costs about 6 instructions per particle and step, under 1 % of a step
    // (docs/reliability.md).
    const bool bad = compute_forces(true, h, keep_pair_forces) != 0.0;
    update_servos(dt);
    update_rve_reference();
    ++steps_;
    if (bad) {
        // The pair forces name the contact at fault: evaluated again at the same positions if the
        // step did not keep them (the state is lost anyway; the last checkpoint is kept).
        if (!keep_pair_forces) compute_forces();
        fail_non_finite();
    }
}

void Simulation::fail_non_finite() const {
    const auto finite = [](const Vec3& a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); };
    const std::size_t n = p_.size(), nw = walls_.size();
    // The lowest id among the bad particles, so the message does not depend on the storage order.
    std::size_t bad = n;
    for (std::size_t i = 0; i < n; ++i)
        if (!(finite(p_.x[i]) && finite(p_.v[i]) && finite(p_.w[i]) && finite(p_.f[i]) && finite(p_.t[i])) &&
            (bad == n || p_.id[i] < p_.id[bad]))
            bad = i;
    if (bad == n) {
        // Everything is finite, but a velocity is so large that the check overflowed.
        std::size_t fastest = 0;
        for (std::size_t i = 1; i < n; ++i)
            if (norm2(p_.v[i]) + norm2(p_.w[i]) > norm2(p_.v[fastest]) + norm2(p_.w[fastest])) fastest = i;
        throw RuntimeFailure(fmt::format(
            "particle {} has a velocity of {:.3g} m/s and an angular velocity of {:.3g} rad/s at t = {} s (step {}): "
            "the time step is too large for the contact stiffness, or the input is unstable",
            n > 0 ? p_.id[fastest] : -1, n > 0 ? norm(p_.v[fastest]) : 0.0, n > 0 ? norm(p_.w[fastest]) : 0.0, time_,
            steps_));
    }
    const std::size_t i = bad;
    const char* what = !finite(p_.x[i])   ? "position"
                       : !finite(p_.f[i]) ? "force"
                       : !finite(p_.t[i]) ? "torque"
                       : !finite(p_.v[i]) ? "velocity"
                                          : "angular velocity";
    std::string culprit;
    auto pair_culprit = [&](std::uint32_t k) {
        if (!culprit.empty() || !pc_.touching[k] || finite(pc_.force[k])) return;
        culprit = fmt::format("; the force of the contact between particles {} and {} is not finite",
                              p_.id[pairs_.owner[k]], p_.id[pairs_.partner[k]]);
    };
    for (std::uint32_t k = pairs_.begin[i]; k < pairs_.begin[i + 1]; ++k) pair_culprit(k);
    const PairList& pl = pairs();
    for (std::uint32_t s = pl.as_partner_begin[i]; s < pl.as_partner_begin[i + 1]; ++s) pair_culprit(pl.as_partner[s]);
    for (std::size_t wl = 0; wl < nw && culprit.empty(); ++wl)
        if (wc_.touching[i * nw + wl] && !finite(wc_.force[i * nw + wl]))
            culprit = fmt::format("; the force of its contact with wall '{}' is not finite", walls_[wl].name);
    throw RuntimeFailure(fmt::format(
        "particle {} has a non-finite {} at t = {} s (step {}){}: the time step is too large for the contact "
        "stiffness, or the input is unstable",
        p_.id[i], what, time_, steps_, culprit));
}

double Simulation::wall_pressure_area(const Wall& w) const {
    if (w.is_plane()) {
        if (w.area > 0.0) return w.area;
        for (const auto& c : walls_)
            if (!c.is_plane()) return kPi * c.radius * c.radius;
        return 0.0;
    }
    double lo = 0.0, hi = 0.0;
    axial_extent(w.normal, lo, hi);
    return 2.0 * kPi * w.radius * std::max(hi - lo, 0.0);
}

double Simulation::wall_pressure_target(const Wall& w) const {
    if (w.control.mode != WallControl::Mode::Pressure) return 0.0;
    const double f = w.control.ramp_time ? std::clamp((time_ - stage_t0_) / *w.control.ramp_time, 0.0, 1.0)
                                         : stage_fraction();
    return w.control.pressure_start + (w.control.pressure_end - w.control.pressure_start) * f;
}

void Simulation::update_servos(double dt) {
    double mean_r = 0.0;
    for (auto& w : walls_) {
        if (w.control.mode != WallControl::Mode::Pressure) continue;
        if (mean_r == 0.0) {
            mean_r = deterministic_sum<double>(p_.size(), [&](std::size_t i) { return p_.radius[i]; }) /
                     std::max<double>(1.0, static_cast<double>(p_.size()));
        }
        const double tau = servo_time_;
        const double target = wall_pressure_target(w) * wall_pressure_area(w);
        const double error = target - w.normal_force;
        const double max_speed = kServoMaxStep * mean_r / tau;
        // A wall that lost its contacts keeps what it last saw: closing the gap at full speed would
        // hit a stiff (bonded) packing far too hard.
        if (w.stiffness > 0.0) {
            w.servo_stiffness = w.stiffness;
            w.servo_damping = w.damping;
        }
        // Without contacts there is no creep to follow: a kept integral would carry the wall away.
        if (w.contacts == 0) w.servo_integral = 0.0;
        double speed = 0.0;
        if (w.servo_stiffness > 0.0) {
            const double rho = w.servo_damping / (w.servo_stiffness * tau);
            const double beta = std::min(kServoIntegralGain * (1.0 + rho), kServoIntegralMax);
            w.servo_integral = std::clamp(w.servo_integral + beta * error * dt / (w.servo_stiffness * tau * tau),
                                          -max_speed, max_speed);
            // Out of contact no damper acts: the wall closes in on the springs' estimate alone.
            const double springs = w.servo_stiffness * tau / kServoGain;
            const double per_step = w.contacts > 0 ? std::max(springs, w.servo_damping / kServoDampedGain) : springs;
            speed = std::clamp(error / per_step + w.servo_integral, -max_speed, max_speed);
        } else if (error > 0.0) {
            speed = max_speed;
        }
        // Planes advance along their normal (towards the particles); cylinders shrink.
        if (w.is_plane())
            w.velocity = speed * w.normal;
        else
            w.radial_velocity = -speed;
    }
}

void Simulation::refresh_servo_time() {
    servo_time_ = time_step_bounds().automatic(kServoTimeFraction);
}

// Normal and tangential stiffness of every particle's contacts, summed per particle [N/m], and
// with ZETA (not null) the largest damping ratio among each particle's contacts (0 without
// contacts): every dashpot is c = 2 zeta sqrt(m* k) on its spring (contact/hertz_mindlin.hpp and
// the neck and bond branches of compute_forces), so a two-body mode of a contact has exactly
// that damping ratio.
void Simulation::contact_stiffness_sums(std::vector<double>& kn, std::vector<double>& kt,
                                        std::vector<double>* zeta) const {
    const std::size_t n = p_.size();
    kn.assign(n, 0.0);
    kt.assign(n, 0.0);
    if (zeta) zeta->assign(n, 0.0);
    const std::size_t nw = walls_.size();
    for (std::size_t i = 0; i < n; ++i) {
        for (std::uint32_t k = pairs_.begin[i]; k < pairs_.begin[i + 1]; ++k) {
            if (!pc_.touching[k]) continue;
            const std::uint32_t j = pairs_.partner[k];
            const double dist = norm(p_.x[j] + shifts_[pairs_.image[k]] - p_.x[i]);
            const double u = p_.radius[i] + p_.radius[j] - dist;
            const double r_star = p_.radius[i] * p_.radius[j] / (p_.radius[i] + p_.radius[j]);
            const PairParameters& pp = pair_params_[std::size_t(p_.material[i]) * nm_ + p_.material[j]];
            // The springs of a neck or a bond act on u - u_v (in tension too), those of its elastic
            // model (disc or Hertz); a frictional contact is Hertz on u with Mindlin's spring.
            const bool bonded = pc_.state[k] != kFrictional;
            const double rsum = p_.radius[i] + p_.radius[j];
            double a = 0.0, b = 0.0;
            if (bonded) {
                const NeckElasticity model =
                    sintering_[std::size_t(p_.material[i]) * nm_ + p_.material[j]]->neck_elasticity;
                const double neck = pc_.neck_radius[k] * rsum, x = u - pc_.viscous_overlap[k] * rsum;
                a = neck_normal_spring(model, pp.e_star, r_star, neck, x).stiffness;
                b = neck_tangential_stiffness(model, pp.g_star, r_star, neck, x);
            } else {
                const double ue = std::max(u, 0.0);
                a = hertz_stiffness(pp.e_star, r_star, ue);
                b = 8.0 * pp.g_star * std::sqrt(r_star * ue);
            }
            kn[i] += a;
            kn[j] += a;
            kt[i] += b;
            kt[j] += b;
            if (zeta) {
                (*zeta)[i] = std::max((*zeta)[i], pp.damping_ratio);
                (*zeta)[j] = std::max((*zeta)[j], pp.damping_ratio);
            }
        }
        for (std::size_t wl = 0; wl < nw; ++wl) {
            const std::size_t c = i * nw + wl;
            if (!wc_.touching[c]) continue;
            const double u = std::max(p_.radius[i] - wc_.lever[c], 0.0);
            const PairParameters& pp = wall_params_[std::size_t(p_.material[i]) * nw + wl];
            const double a = hertz_stiffness(pp.e_star, p_.radius[i], u);
            const double b = 8.0 * pp.g_star * std::sqrt(p_.radius[i] * u);
            kn[i] += a;
            kt[i] += b;
            if (zeta) (*zeta)[i] = std::max((*zeta)[i], pp.damping_ratio);
        }
    }
}

Simulation::TimeStepBounds Simulation::time_step_bounds() const {
    const std::size_t n = p_.size();
    double dt_r = std::numeric_limits<double>::infinity(), dt_rd = dt_r;
    // Rayleigh step of every particle with its scaled mass, and that times the damped ratio of its
    // material's most damped interaction.
    for (std::size_t i = 0; i < n; ++i) {
        const MaterialConfig& m = particle_material(i);
        const double r = p_.radius[i];
        const double rho = 1.0 / (p_.inv_mass[i] * 4.0 / 3.0 * kPi * r * r * r);
        const double g = m.young_modulus / (2.0 * (1.0 + m.poisson_ratio));
        const double t = kPi * r * std::sqrt(rho / g) / (0.1631 * m.poisson_ratio + 0.8766);
        dt_r = std::min(dt_r, t);
        dt_rd = std::min(dt_rd, t * damped_step_ratio(zeta_of_material_[p_.material[i]]));
    }
    // Gershgorin bound on the contact stiffness matrix, summed over each particle's contacts:
    // omega^2 <= 2 sum(k_n + k_t) / m (translation) and 2 sum(k_t) r^2 / I (rotation). The damped
    // step of that frequency, with the largest damping ratio zeta of the particle's contacts
    // (gamma = 2 zeta omega), is damped_critical_step. It leaves out the coupling of translation
    // and rotation in the slip mode (docs/design.md).
    std::vector<double> kn, kt, zeta;
    contact_stiffness_sums(kn, kt, &zeta);
    double stability = std::numeric_limits<double>::infinity(), omega2 = 0.0;
    std::size_t stiffest = n;
    for (std::size_t i = 0; i < n; ++i) {
        const double r = p_.radius[i];
        const double o = std::max(2.0 * (kn[i] + kt[i]) * p_.inv_mass[i], 2.0 * kt[i] * r * r * p_.inv_inertia[i]);
        if (!(o > 0.0)) continue;
        omega2 = std::max(omega2, o);
        const double s = damped_critical_step(o, 2.0 * zeta[i] * std::sqrt(o));
        if (s < stability) {
            stability = s;
            stiffest = i;
        }
    }
    TimeStepBounds b;
    b.rayleigh = dt_r;
    b.rayleigh_damped = dt_rd;
    b.stability = stability;
    b.undamped = omega2 > 0.0 ? 2.0 / std::sqrt(omega2) : std::numeric_limits<double>::infinity();
    if (stiffest < n) b.particle = p_.id[stiffest];
    return b;
}

double Simulation::TimeStepBounds::automatic(double safety) const {
    return std::min(safety * std::min(rayleigh, undamped), kDampedStepFraction * std::min(stability, rayleigh_damped));
}

double Simulation::critical_time_step() const {
    return time_step_bounds().automatic(case_.simulation.time_step_safety);
}


double Simulation::kinetic_energy() const {
    return deterministic_sum<double>(p_.size(), [&](std::size_t i) {
        return 0.5 * norm2(p_.v[i]) / p_.inv_mass[i] + 0.5 * norm2(p_.w[i]) / p_.inv_inertia[i];
    });
}

double Simulation::fluctuating_kinetic_energy() const {
    // Mass-weighted moments of positions and velocities about the centre of mass, then the
    // least-squares velocity gradient L = (sum m dv dx^T)(sum m dx dx^T)^-1 of the affine flow.
    struct Moments {
        double m = 0.0;
        Vec3 mx{}, mv{};
        Mat3 mxx{}, mvx{};
        Moments& operator+=(const Moments& o) {
            m += o.m;
            mx += o.mx;
            mv += o.mv;
            mxx += o.mxx;
            mvx += o.mvx;
            return *this;
        }
    };
    const std::size_t n = p_.size();
    if (n == 0) return 0.0;
    const Vec3 x0 = p_.x[0];  // a reference point keeps the sums well conditioned
    const Moments s = deterministic_sum<Moments>(n, [&](std::size_t i) {
        const double m = 1.0 / p_.inv_mass[i];
        const Vec3 x = p_.x[i] - x0;
        Moments r;
        r.m = m;
        r.mx = m * x;
        r.mv = m * p_.v[i];
        add_outer(r.mxx, m * x, x);
        add_outer(r.mvx, m * p_.v[i], x);
        return r;
    });
    const Vec3 xc = (1.0 / s.m) * s.mx, vc = (1.0 / s.m) * s.mv;
    Mat3 cxx = s.mxx, cvx = s.mvx;
    cxx += outer(-s.m * xc, xc);  // central moments
    cvx += outer(-s.m * vc, xc);
    const Mat3 grad = cvx * inverse_or_zero(cxx);
    return deterministic_sum<double>(n, [&](std::size_t i) {
        const Vec3 x = p_.x[i] - x0 - xc;
        const Vec3 dv = p_.v[i] - vc - grad * x;
        return 0.5 * norm2(dv) / p_.inv_mass[i] + 0.5 * norm2(p_.w[i]) / p_.inv_inertia[i];
    });
}

int Simulation::contact_count() const {
    std::size_t c = 0;
    for (auto t : pc_.touching) c += t;
    for (auto t : wc_.touching) c += t;
    return static_cast<int>(c);
}

double Simulation::solid_volume() const {
    return deterministic_sum<double>(p_.size(), [&](std::size_t i) {
        const double r = p_.radius[i];
        return 4.0 / 3.0 * kPi * r * r * r;
    });
}

void Simulation::axial_extent(const Vec3& axis, double& lo, double& hi) const {
    // Two planes facing each other along the axis bound the specimen; otherwise the particles do.
    const Wall* low = nullptr;
    const Wall* high = nullptr;
    for (const auto& w : walls_) {
        if (!w.is_plane()) continue;
        const double c = dot(w.normal, axis);
        if (c > 1.0 - 1e-9 && !low) low = &w;
        if (c < -1.0 + 1e-9 && !high) high = &w;
    }
    if (low && high) {
        lo = dot(low->point, axis);
        hi = dot(high->point, axis);
        return;
    }
    lo = std::numeric_limits<double>::max();
    hi = -lo;
    for (std::size_t i = 0; i < p_.size(); ++i) {
        const double s = dot(p_.x[i], axis);
        lo = std::min(lo, s - p_.radius[i]);
        hi = std::max(hi, s + p_.radius[i]);
    }
    if (p_.size() == 0) lo = hi = 0.0;
}

bool Simulation::walls_hold_specimen() const {
    // Without walls there is nothing to let go: the RVE is the interface's (periodic box or extent).
    if (walls_.empty()) return true;
    for (int k = 0; k < 3; ++k)
        if (box_.periodic[k]) return true;
    const auto holds = [&](const Wall& w) {
        return w.control.mode != WallControl::Mode::Pressure || wall_pressure_target(w) != 0.0;
    };
    for (std::size_t a = 0; a < walls_.size(); ++a) {
        const Wall& w = walls_[a];
        if (!holds(w)) continue;
        if (!w.is_plane()) return true;
        for (std::size_t b = a + 1; b < walls_.size(); ++b)
            if (walls_[b].is_plane() && holds(walls_[b]) && dot(w.normal, walls_[b].normal) < -1.0 + 1e-9)
                return true;
    }
    return false;
}

bool Simulation::rve_is_specimen() const {
    if (case_.stages.empty()) return false;
    switch (case_.stages[stage_].rve) {
        case StageConfig::Rve::Walls:
            return false;
        case StageConfig::Rve::Specimen:
            return true;
        case StageConfig::Rve::Auto:
            break;
    }
    return !walls_hold_specimen();
}

double Simulation::rve_volume() const {
    return rve_is_specimen() ? specimen_volume() : walls_volume();
}

void Simulation::update_rve_reference() {
    if (!rve_is_specimen()) {
        rve_reference_volume_ = 0.0;
        rve_reference_id_.clear();
        rve_reference_x_.clear();
        return;
    }
    if (rve_reference_volume_ > 0.0) return;
    const std::size_t n = p_.size();
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p_.id[a] < p_.id[b]; });
    rve_reference_id_.resize(n);
    rve_reference_x_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        rve_reference_id_[k] = p_.id[order[k]];
        rve_reference_x_[k] = p_.x[order[k]];
    }
    rve_reference_volume_ = walls_volume();
}

double Simulation::specimen_volume() const {
    const std::size_t n = p_.size();
    if (!(rve_reference_volume_ > 0.0) || rve_reference_id_.size() != n || n < 4) return walls_volume();
    // F = (sum dx dX^T)(sum dX dX^T)^-1 over the centres, dX and dx about their means.
    struct Moments {
        double m = 0.0;
        Vec3 sx{}, sy{};
        Mat3 xx{}, yx{};
        Moments& operator+=(const Moments& o) {
            m += o.m;
            sx += o.sx;
            sy += o.sy;
            xx += o.xx;
            yx += o.yx;
            return *this;
        }
    };
    const Vec3 x0 = rve_reference_x_[0];
    const Moments s = deterministic_sum<Moments>(n, [&](std::size_t i) {
        const auto it = std::lower_bound(rve_reference_id_.begin(), rve_reference_id_.end(), p_.id[i]);
        const Vec3 x = rve_reference_x_[static_cast<std::size_t>(it - rve_reference_id_.begin())] - x0;
        const Vec3 y = p_.x[i] - x0;
        Moments r;
        r.m = 1.0;
        r.sx = x;
        r.sy = y;
        add_outer(r.xx, x, x);
        add_outer(r.yx, y, x);
        return r;
    });
    const Vec3 xc = (1.0 / s.m) * s.sx, yc = (1.0 / s.m) * s.sy;
    Mat3 cxx = s.xx, cyx = s.yx;
    cxx += outer(-s.m * xc, xc);
    cyx += outer(-s.m * yc, xc);
    const Mat3 f = cyx * inverse_or_zero(cxx);
    const auto& m = f.m;
    const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    return det > 0.0 ? rve_reference_volume_ * det : walls_volume();
}

double Simulation::walls_volume() const {
    for (const auto& w : walls_) {
        if (w.is_plane()) continue;
        double lo = 0.0, hi = 0.0;
        axial_extent(w.normal, lo, hi);
        return kPi * w.radius * w.radius * std::max(hi - lo, 0.0);
    }
    double v = 1.0;
    for (int k = 0; k < 3; ++k) {
        if (box_.periodic[k]) {
            v *= box_.length(k);
            continue;
        }
        Vec3 axis{};
        axis[k] = 1.0;
        double lo = 0.0, hi = 0.0;
        axial_extent(axis, lo, hi);
        v *= std::max(hi - lo, 0.0);
    }
    return v;
}

}  // namespace sdem
