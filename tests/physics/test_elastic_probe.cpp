// The specimen measured by itself: the RVE once the walls let go, the release ramp of a wall
// ("current"), and the effective elastic constants of the small-strain probe against the closed
// form of a bonded simple cubic lattice.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "sinterdem/analysis/elastic_probe.hpp"
#include "sinterdem/analysis/stress.hpp"
#include "sinterdem/contact/sintering.hpp"
#include "sinterdem/core/constants.hpp"
#include "sinterdem/driver/checkpoint.hpp"
#include "sinterdem/engine/simulation.hpp"
#include "sinterdem/generate/specimen.hpp"
#include "sinterdem/io/case_reader.hpp"
#include "support/rig.hpp"

namespace {

using sdem::Vec3;

std::string fmt9(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.9g", v);
    return b;
}

constexpr double kRadius = 1e-5, kYoung = 1e9, kPoisson = 0.3;
constexpr int kSide = 3;

// An n^3 simple cubic lattice of equal spheres at spacing d in a box of six planes at the cells'
// outer faces (x, y, z in [0, n d]): with d < 2r each pair overlaps by u0 = 2r - d and each wall
// contact by u0/2, which carries the same Hertz force (E* and R* of a rigid wall are twice the
// pair's and R* is r against r/2), so the lattice is in equilibrium.
sdem::Case lattice_case(double d, double box_side) {
    sdem::Case c = rig::base_case();
    c.materials.push_back(rig::material("m", 1000.0, kYoung, kPoisson));
    c.materials.push_back(rig::rigid_material("rigid"));
    c.interactions.push_back(rig::damping_ratio("m", "m", 0.3));
    c.interactions.push_back(rig::damping_ratio("m", "rigid", 0.3));
    int id = 0;
    for (int i = 0; i < kSide; ++i)
        for (int j = 0; j < kSide; ++j)
            for (int k = 0; k < kSide; ++k)
                c.particles.records.push_back(
                    rig::particle(id++, "m", {(i + 0.5) * d, (j + 0.5) * d, (k + 0.5) * d}, kRadius));
    const char* names[3][2] = {{"x0", "x1"}, {"y0", "y1"}, {"z0", "z1"}};
    for (int a = 0; a < 3; ++a) {
        Vec3 e{};
        e[a] = 1.0;
        Vec3 far{};
        far[a] = box_side;
        auto lo = rig::plane(names[a][0], "rigid", {0, 0, 0}, e);
        auto hi = rig::plane(names[a][1], "rigid", far, -1.0 * e);
        lo.area = hi.area = box_side * box_side;
        c.walls.push_back(lo);
        c.walls.push_back(hi);
    }
    return c;
}

// The lattice bonded: a short stage above the onset of a sintering pair that hardly diffuses (the
// necks form at the overlap present and do not creep), then the stages of the test below it.
sdem::Case bonded_lattice_case(double d,
                               sdem::NeckElasticity model = sdem::SinteringConfig{}.neck_elasticity) {
    sdem::Case c = lattice_case(d, kSide * d);
    sdem::SinteringConfig s = rig::table1_nial_nial();
    s.neck_elasticity = model;
    s.onset_temperature = 300.0;
    s.activation_enthalpy = 3e5;
    s.driving_force = false;
    c.interactions[0].sintering = s;
    c.stages.clear();
    c.stages.push_back(rig::stage("bond", 1.0, 301.0));
    c.stages.push_back(rig::stage("hold", 1.0, 293.0));
    return c;
}

double pair_e_star() {
    return 1.0 / (2.0 * (1.0 - kPoisson * kPoisson) / kYoung);
}

// Bonds the lattice of SIM (stage 0 for a few steps, then stage 1 from time t).
void bond(sdem::Simulation& sim, double dt) {
    rig::run_for(sim, 5 * dt, dt);
    sim.begin_stage(1, sim.time());
    rig::run_for(sim, 5 * dt, dt);
    for (std::size_t k = 0; k < sim.pairs().size(); ++k)
        if (sim.pair_contacts().touching[k]) {
            ASSERT_EQ(sim.pair_contacts().state[k], sdem::kBond);
        }
}

// The density of the simple cubic lattice of SIM as it is, from the spread of the centres along
// each axis: over its cells, V_p / (d_x d_y d_z), or over its envelope, n^3 V_p over the product
// of (n - 1) d + 2r (what walls touching it without load bound: sintered spheres overlap, so the
// two differ by the surface's half overlap).
double lattice_density(const sdem::Simulation& sim, bool envelope = false) {
    const auto& p = sim.particles();
    double v = 1.0;
    for (int a = 0; a < 3; ++a) {
        double lo = 1e300, hi = -1e300;
        for (std::size_t i = 0; i < p.size(); ++i) {
            lo = std::min(lo, p.x[i][a]);
            hi = std::max(hi, p.x[i][a]);
        }
        v *= envelope ? (hi - lo + 2.0 * kRadius) / kSide : (hi - lo) / (kSide - 1);
    }
    return 4.0 / 3.0 * sdem::kPi * kRadius * kRadius * kRadius / v;
}

TEST(SpecimenRve, ReleasedLatticeGivesItsTrueDensity) {
    // The preloaded bonded lattice fills the walls' box exactly (walls at its cells' faces). The
    // x1, y1 and z1 walls let go (ramped to zero from their load); the lattice springs out to its
    // free spacing, then x1 moves off. The specimen's volume, the walls' at the release times det F
    // of the centres' motion, gives the lattice's density over its envelope all along; the
    // walls' space is more than 1 % off once x1 has moved.
    const double u0 = 1e-3 * kRadius, d = 2.0 * kRadius - u0;
    sdem::Case c = bonded_lattice_case(d);
    c.simulation.local_damping = 0.7;
    const double dt = 0.2 * sdem::Simulation(c).critical_time_step();
    sdem::WallControl release;
    release.mode = sdem::WallControl::Mode::Pressure;
    release.pressure_from_current = true;
    release.ramp_time = 2000 * dt;
    c.stages.push_back(rig::stage("release", 1.0));
    for (const char* w : {"x1", "y1", "z1"}) c.stages[2].walls[w] = release;
    sdem::WallControl away;
    away.mode = sdem::WallControl::Mode::Velocity;
    away.velocity = Vec3{0.1 * kRadius / (1000 * dt), 0, 0};
    c.stages.push_back(rig::stage("away", 1.0));
    c.stages[3].walls["x1"] = away;
    c.stages[3].rve = sdem::StageConfig::Rve::Specimen;
    sdem::Simulation sim(c);
    bond(sim, dt);
    EXPECT_TRUE(sim.walls_hold_specimen());
    EXPECT_NEAR(sim.solid_volume() / sim.rve_volume(), lattice_density(sim), 1e-12);
    sim.begin_stage(2, sim.time());
    // While their pressure ramps down the walls still hold it.
    rig::run_for(sim, 1000 * dt, dt);
    EXPECT_FALSE(sim.rve_is_specimen());
    rig::run_for(sim, 1100 * dt, dt);
    ASSERT_TRUE(sim.rve_is_specimen());
    // Three fixed planes support the lattice, none confines it.
    EXPECT_FALSE(sim.walls_hold_specimen());
    rig::run_for(sim, 4000 * dt, dt);
    const double free_density = lattice_density(sim, true);
    EXPECT_LT(lattice_density(sim),
              (1.0 - 1e-4) * sdem::kPi / 6.0 * std::pow(2.0 * kRadius / d, 3.0));  // it expanded
    // To within the walls' own error when they let go (their servos lag the lattice by a fraction
    // of the preload overlap, u0/2 = 8e-5 of the box).
    EXPECT_NEAR(sim.solid_volume() / sim.rve_volume(), free_density, 1e-4 * free_density);
    sim.begin_stage(3, sim.time());
    rig::run_for(sim, 1000 * dt, dt);
    EXPECT_TRUE(sim.rve_is_specimen());
    EXPECT_NEAR(sim.solid_volume() / sim.rve_volume(), lattice_density(sim, true), 1e-4 * free_density);
    EXPECT_LT(sim.solid_volume() / sim.walls_volume(), 0.99 * lattice_density(sim, true));
}

class BondedLattice : public ::testing::TestWithParam<sdem::NeckElasticity> {};

TEST_P(BondedLattice, ProbeMatchesTheClosedForm) {
    // Simple cubic with central bonds of stiffness k_n at spacing d: C11 = k_n/d, C12 = C13 = 0.
    // The oedometric probe gives sigma_zz = k_n/d e, sigma_xx = 0; so E = k_n/d, nu = 0 and the
    // lateral probe gives C11 + C12 = k_n/d. The tangential springs carry nothing in these
    // strains (a bond's two ends move apart along it or not at all).
    const double u0 = 1e-3 * kRadius, d = 2.0 * kRadius - u0;
    sdem::Simulation sim(bonded_lattice_case(d, GetParam()));
    const double dt = 0.2 * sim.critical_time_step();
    bond(sim, dt);
    // k_n from the bond law's own stiffness at the state of a bond.
    double k_n = 0.0, spacing = 0.0;
    const auto& p = sim.particles();
    for (std::size_t k = 0; k < sim.pairs().size() && k_n == 0.0; ++k) {
        if (!sim.pair_contacts().touching[k]) continue;
        const std::size_t i = sim.pairs().owner[k], j = sim.pairs().partner[k];
        spacing = norm(p.x[j] - p.x[i]);
        const double rsum = p.radius[i] + p.radius[j];
        k_n = sdem::cohesive_bond_normal(GetParam(), pair_e_star(), p.radius[i] * p.radius[j] / rsum,
                                         sim.pair_contacts().neck_radius[k] * rsum, rsum - spacing,
                                         sim.pair_contacts().viscous_overlap[k] * rsum)
                  .stiffness;
    }
    ASSERT_GT(k_n, 0.0);
    const double c11 = k_n / spacing;
    const sdem::ElasticProbeResult r = sdem::elastic_probe(sim, dt);
    EXPECT_TRUE(r.converged);
    EXPECT_NEAR(r.c33, c11, 1e-3 * c11);
    EXPECT_NEAR(r.c11_plus_c12, c11, 1e-3 * c11);
    EXPECT_NEAR(r.c13, 0.0, 1e-3 * c11);
    EXPECT_NEAR(r.young_modulus, c11, 1e-3 * c11);
    EXPECT_NEAR(r.poisson_ratio, 0.0, 1e-3);
    // The probe's strain is the particles' own, along the axis only (less than e where the wall
    // contacts are softer than the bonds: they take part of the walls' displacement).
    EXPECT_GT(r.strain_axial.m[2][2], 0.5e-5);
    EXPECT_LE(r.strain_axial.m[2][2], 1e-5 * (1.0 + 1e-6));
    EXPECT_NEAR(r.strain_axial.m[0][0], 0.0, 1e-3 * r.strain_axial.m[2][2]);
    // The run's own state is untouched.
    EXPECT_EQ(sim.walls()[5].point.z, kSide * d);
}

INSTANTIATE_TEST_SUITE_P(ElasticProbe, BondedLattice,
                         ::testing::Values(sdem::NeckElasticity::Disc, sdem::NeckElasticity::Hertz),
                         [](const auto& param_info) {
                             return std::string(param_info.param == sdem::NeckElasticity::Disc ? "Disc"
                                                                                               : "Hertz");
                         });

// --- Periodic bonded lattices against the closed form ------------------------------------------
//
// Every nearest-neighbour pair at distance d is a bond with a normal spring k_n and a shear spring
// k_t (the disc neck: k_n = 2 E* a, k_t = 8 G* a, docs/sintering.md "One elastic neck"); there is
// no rolling or twisting resistance. Under a homogeneous symmetric strain eps the bond along n has
// the relative displacement d eps n: the normal spring sees d n.eps.n, the shear spring the
// tangential part d (eps n - (n.eps.n) n) (the contact kinematics are objective: a rigid rotation
// of the pair loads neither). The affine state is an equilibrium with no particle rotation in a
// lattice where every particle is a centre of symmetry and the bonds' fabric sum n (x) n is
// isotropic (simple cubic, FCC): the forces of the bonds along n and -n cancel, and the torque on a
// particle, (d/2) sum n x F_t = (d/2) k_t d sum n x (eps n) = (k_t d^2 / 2) e_ilj eps_jk sum n_l n_k,
// is the contraction of a symmetric eps with an isotropic fabric: 0. The energy is convex in the
// rotations (a uniform rotation t adds d t x n to the bonds' shear with the opposite sign for
// orthogonal bonds), so t = 0 is the minimum; a chequerboard of opposite rotations (gears) costs
// nothing and couples to no strain. The energy density is then
//   W = 1/(2V) sum_bonds d^2 [k_n (n.eps.n)^2 + k_t (|eps n|^2 - (n.eps.n)^2)],
// and C_ijkl its second derivatives. Simple cubic (V = d^3 per particle, bonds x, y, z):
//   C11 = k_n/d,  C12 = 0,  C44 = k_t/(2d)
// (under eps_xy = g the x and y bonds each shear by d g, with torques of opposite sign). FCC (V =
// d^3/sqrt(2) per particle, six bonds <110>/sqrt(2) per particle):
//   C11 = sqrt(2) (k_n + k_t)/d,  C12 = (k_n - k_t)/(sqrt(2) d),  C44 = (k_n + k_t)/(sqrt(2) d)
// (k_t = 0 gives the Cauchy relation C12 = C44 of central forces). The probe's axial and lateral
// strains along the cube axes give C33 = C11, C13 = C12, C11 + C12, and the uniaxial E and
// nu = C12/(C11 + C12) = (k_n - k_t)/(3 k_n + k_t) for FCC. C44 is the response to the pure shear
// diag(g, -g, 0) of a lattice turned by 45 degrees about z (its x axis along the cube's [110]): in
// the cube's axes that is eps_xy = g, so sigma = 2 C44 g diag(1, -1, 0).
//
// The engine's box is fixed; a strained state is a new simulation of the case with the box
// stretched by (1 + g_kk), given the saved state of the reference (a checkpoint) and mapped with
// strain_affinely. The reference is all but stress-free (the bonds are cooled to a leftover elastic
// overlap of 1e-3 of the probe's displacement), so no pre-stress term enters.

constexpr double kExpansion = 1e-5, kBondTemperature = 301.0;

struct LatticeCell {
    Vec3 size;                // the periodic cell [m]
    std::vector<Vec3> basis;  // fractional positions in it
    int count[3];             // cells along x, y, z
};

// The four lattices at nearest-neighbour distance d; boxes at least 2.8 d wide.
LatticeCell simple_cubic(double d) {
    return {{d, d, d}, {{0, 0, 0}}, {3, 3, 3}};
}
LatticeCell simple_cubic_turned(double d) {
    const double s = std::sqrt(2.0) * d;
    return {{s, s, d}, {{0, 0, 0}, {0.5, 0.5, 0}}, {2, 2, 3}};
}
LatticeCell fcc(double d) {
    const double s = std::sqrt(2.0) * d;
    return {{s, s, s}, {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}}, {2, 2, 2}};
}
LatticeCell fcc_turned(double d) {
    return {{d, d, std::sqrt(2.0) * d}, {{0, 0, 0}, {0.5, 0.5, 0.5}}, {3, 3, 2}};
}

// The lattice in its periodic box (the points a quarter cell off the faces), bonded at
// kBondTemperature, then held at HOLD (below the onset).
sdem::Case periodic_lattice_case(const LatticeCell& cell, double hold) {
    sdem::Case c = rig::base_case();
    sdem::MaterialConfig m = rig::material("m", 1000.0, kYoung, kPoisson);
    m.thermal_expansion = kExpansion;
    c.materials.push_back(m);
    c.interactions.push_back(rig::damping_ratio("m", "m", 0.3));
    sdem::SinteringConfig s = rig::table1_nial_nial();
    s.onset_temperature = 300.0;
    s.activation_enthalpy = 3e5;
    s.driving_force = false;
    c.interactions[0].sintering = s;
    int id = 0;
    for (int i = 0; i < cell.count[0]; ++i)
        for (int j = 0; j < cell.count[1]; ++j)
            for (int k = 0; k < cell.count[2]; ++k)
                for (const Vec3& b : cell.basis)
                    c.particles.records.push_back(
                        rig::particle(id++, "m",
                                      {(i + b.x + 0.25) * cell.size.x, (j + b.y + 0.25) * cell.size.y,
                                       (k + b.z + 0.25) * cell.size.z},
                                      kRadius));
    c.domain.present = true;
    c.domain.min = Vec3{};
    c.domain.max =
        Vec3{cell.count[0] * cell.size.x, cell.count[1] * cell.size.y, cell.count[2] * cell.size.z};
    c.domain.periodic = {true, true, true};
    c.stages.clear();
    c.stages.push_back(rig::stage("bond", 1.0, kBondTemperature));
    c.stages.push_back(rig::stage("hold", 1.0, hold));
    return c;
}

// A strained state of REF (diagonal G): the case's box stretched by 1 + G_kk about ORIGIN, REF's
// state restored into it and mapped by strain_affinely.
std::unique_ptr<sdem::Simulation> strained_periodic_copy(const sdem::Simulation& ref, const sdem::Mat3& g,
                                                         const Vec3& origin) {
    sdem::Case c = ref.config();
    for (int k = 0; k < 3; ++k) {
        c.domain.min[k] = origin[k] + (1.0 + g.m[k][k]) * (c.domain.min[k] - origin[k]);
        c.domain.max[k] = origin[k] + (1.0 + g.m[k][k]) * (c.domain.max[k] - origin[k]);
    }
    auto s = std::make_unique<sdem::Simulation>(c);
    const sdem::Checkpoint cp =
        sdem::decode_checkpoint(sdem::encode_checkpoint(ref, sdem::RunnerState{}, 0), "<reference>");
    sdem::restore_simulation(*s, cp, "<reference>");
    s->strain_affinely(g, origin);
    return s;
}

struct BondedPeriodicLattice {
    std::unique_ptr<sdem::Simulation> sim;
    double dt = 0.0, k_n = 0.0, k_t = 0.0, d = 0.0;
};

// The bonded lattice of CELL at spacing d = 2r - 1e-3 r, cooled to an elastic overlap of the bonds
// of 1e-3 of the probe's displacement d e: the hold temperature where r(T) (1 - u_v/(2r)) = (d + x)/2,
// u_v/(2r) the bond's stored viscous overlap (found on a first run). k_n and k_t are the closed
// forms 2 E* a and 8 G* a of the bond's neck radius a, from the material's E and nu.
BondedPeriodicLattice bonded_periodic_lattice(LatticeCell (*make)(double)) {
    const double d = 2.0 * kRadius * (1.0 + kExpansion * (kBondTemperature - 293.0)) - 1e-3 * kRadius;
    const LatticeCell cell = make(d);
    const auto settle = [&](double hold, BondedPeriodicLattice& out) {
        out.sim = std::make_unique<sdem::Simulation>(periodic_lattice_case(cell, hold));
        out.dt = 0.2 * out.sim->critical_time_step();
        bond(*out.sim, out.dt);
    };
    BondedPeriodicLattice first;
    settle(293.0, first);
    const auto& pc = first.sim->pair_contacts();
    std::size_t bonded = 0;
    while (!pc.touching[bonded]) ++bonded;
    const double c = pc.viscous_overlap[bonded];
    const double leftover = 1e-3 * sdem::ElasticProbeOptions{}.strain * d;
    const double hold = 293.0 + ((d + leftover) / (2.0 * (1.0 - c) * kRadius) - 1.0) / kExpansion;
    BondedPeriodicLattice l;
    settle(hold, l);
    l.d = d;
    const auto& p = l.sim->particles();
    const auto& lpc = l.sim->pair_contacts();
    const std::size_t i = l.sim->pairs().owner[bonded], j = l.sim->pairs().partner[bonded];
    const double a = lpc.neck_radius[bonded] * (p.radius[i] + p.radius[j]);
    const double shear = kYoung / (2.0 * (1.0 + kPoisson));
    l.k_n = 2.0 * pair_e_star() * a;
    l.k_t = 8.0 * (shear / (2.0 * (2.0 - kPoisson))) * a;
    return l;
}

sdem::ElasticProbeOptions periodic_probe() {
    sdem::ElasticProbeOptions o;
    o.strained_copy = strained_periodic_copy;
    return o;
}

// The probes relax to an unbalanced-force ratio of 1e-5 from states whose geometric nonlinearity is
// of the order of the strain e = 1e-5 (removed to e^2 by the central difference): 1e-4 of the
// stiffness covers both, ten times over.
constexpr double kLatticeTolerance = 1e-4;

TEST(PeriodicBondedLattice, SimpleCubicProbeGivesC11AndNoC12) {
    BondedPeriodicLattice l = bonded_periodic_lattice(simple_cubic);
    ASSERT_EQ(l.sim->pair_contacts().state[0], sdem::kBond);
    const sdem::ElasticProbeResult r = sdem::elastic_probe(*l.sim, l.dt, periodic_probe());
    EXPECT_TRUE(r.converged);
    const double c11 = l.k_n / l.d;
    RecordProperty("c33_over_closed_form", fmt9(r.c33 / c11));
    EXPECT_NEAR(r.c33, c11, kLatticeTolerance * c11);
    EXPECT_NEAR(r.c11_plus_c12, c11, kLatticeTolerance * c11);
    EXPECT_NEAR(r.c13, 0.0, kLatticeTolerance * c11);
    EXPECT_NEAR(r.poisson_ratio, 0.0, kLatticeTolerance);
    // The box sets the strain: the centres follow it affinely.
    EXPECT_NEAR(r.strain_axial.m[2][2], 1e-5, kLatticeTolerance * 1e-5);
}

TEST(PeriodicBondedLattice, FccProbeSeesTheShearSprings) {
    // The bonds at 45 degrees to the probe's strains load the shear springs: C11, C12 and nu depend
    // on k_t/k_n (0.82 here). Shear springs that kept their state through the probe's strain (k_t
    // seen as 0) would give nu = 1/3, k_t ten times larger nu = -0.64.
    BondedPeriodicLattice l = bonded_periodic_lattice(fcc);
    const sdem::ElasticProbeResult r = sdem::elastic_probe(*l.sim, l.dt, periodic_probe());
    EXPECT_TRUE(r.converged);
    const double c11 = std::sqrt(2.0) * (l.k_n + l.k_t) / l.d;
    const double c12 = (l.k_n - l.k_t) / (std::sqrt(2.0) * l.d);
    const double nu = (l.k_n - l.k_t) / (3.0 * l.k_n + l.k_t), young = c11 - 2.0 * c12 * c12 / (c11 + c12);
    RecordProperty("c33_over_closed_form", fmt9(r.c33 / c11));
    RecordProperty("c13_over_closed_form", fmt9(r.c13 / c12));
    RecordProperty("poisson_ratio", fmt9(r.poisson_ratio));
    EXPECT_NEAR(r.c33, c11, kLatticeTolerance * c11);
    EXPECT_NEAR(r.c13, c12, kLatticeTolerance * c11);
    EXPECT_NEAR(r.c11_plus_c12, c11 + c12, kLatticeTolerance * c11);
    EXPECT_NEAR(r.young_modulus, young, kLatticeTolerance * c11);
    EXPECT_NEAR(r.poisson_ratio, nu, kLatticeTolerance);
    EXPECT_NEAR(r.isotropy, 1.0, kLatticeTolerance);
}

// C44 from the pure shear diag(g, -g, 0) of a lattice turned by 45 degrees: (s_xx - s_yy) / (4 g)
// by central differences, each state relaxed like the probe's; the particles feel no torque.
double turned_c44(BondedPeriodicLattice& l) {
    const double g = sdem::ElasticProbeOptions{}.strain;
    double s[2] = {};
    for (int side = 0; side < 2; ++side) {
        sdem::Mat3 strain;
        strain.m[0][0] = side == 0 ? g : -g;
        strain.m[1][1] = -strain.m[0][0];
        std::unique_ptr<sdem::Simulation> sim = strained_periodic_copy(*l.sim, strain, Vec3{});
        sim->set_local_damping(0.7);
        sim->stop_particles();
        rig::run_for(*sim, 200 * l.dt, l.dt);
        double torque = 0.0;
        for (std::size_t i = 0; i < sim->particles().size(); ++i)
            torque = std::max(torque, norm(sim->particles().t[i]));
        // The shear spring's torque d/2 k_t d g of one bond sets the scale.
        EXPECT_LT(torque, 1e-6 * 0.5 * l.d * l.k_t * l.d * g);
        const sdem::Simulation::ForceBalance fb = sim->force_balance();
        EXPECT_LT(fb.mean_net, 1e-5 * fb.mean_contact);
        const sdem::Mat3 sigma = sdem::rve_stress_from_contacts(*sim).total;
        s[side] = sigma.m[0][0] - sigma.m[1][1];
        EXPECT_NEAR(sigma.m[0][1], 0.0, 1e-9 * std::abs(s[side]));
    }
    return (s[0] - s[1]) / 2.0 / (4.0 * g);
}

TEST(PeriodicBondedLattice, SimpleCubicShearModulusIsHalfTheShearSpring) {
    BondedPeriodicLattice l = bonded_periodic_lattice(simple_cubic_turned);
    const double c44 = turned_c44(l), closed = l.k_t / (2.0 * l.d);
    RecordProperty("c44_over_closed_form", fmt9(c44 / closed));
    EXPECT_NEAR(c44, closed, kLatticeTolerance * closed);
}

TEST(PeriodicBondedLattice, FccShearModulus) {
    BondedPeriodicLattice l = bonded_periodic_lattice(fcc_turned);
    const double c44 = turned_c44(l), closed = (l.k_n + l.k_t) / (std::sqrt(2.0) * l.d);
    RecordProperty("c44_over_closed_form", fmt9(c44 / closed));
    EXPECT_NEAR(c44, closed, kLatticeTolerance * closed);
}

// A random NiAl-Al2O3 packing (the study's phases and laws, 100 particles in a die of 16 um),
// pressed to 30 MPa, heated through the three sintering onsets to 1673 K and cooled under the
// punch, stepped as the runner does (the automatic step and per-particle masses, refreshed every
// 100 steps).
const char* const kSinteredPacking = R"(
[simulation]
mass_scaling = "auto"
time_step = 0.1
local_damping = 0.3
seed = 1
gravity = [0.0, 0.0, 0.0]

[[material]]
name = "NiAl"
density = 5910.0
young_modulus = 183e9
poisson_ratio = 0.34
thermal_expansion = 11.5e-6
reference_temperature = 293.0

[[material]]
name = "Al2O3"
density = 3970.0
young_modulus = 404e9
poisson_ratio = 0.232
thermal_expansion = 7.4e-6
reference_temperature = 293.0

[[material]]
name = "die_steel"
density = 7850.0
young_modulus = inf
poisson_ratio = 0.3
reference_temperature = 293.0

[[interaction]]
materials = ["NiAl", "NiAl"]
friction = 0.3
damping_ratio = 0.3
[interaction.sintering]
onset_temperature = 1273.0
neck_elasticity = "disc"
activation_range = 40.0
driving_force_radius = "min"
atomic_volume = 1.20e-29
diffusion_prefactor = 2.55e-5
activation_enthalpy = 185e3
grain_boundary_width = 0.5e-9
dihedral_angle = 147.0
surface_energy = 1.57

[[interaction]]
materials = ["NiAl", "Al2O3"]
friction = 0.3
damping_ratio = 0.3
[interaction.sintering]
onset_temperature = 1373.0
atomic_volume = 9.01e-30
diffusion_prefactor = 3e-2
activation_enthalpy = 280e3
grain_boundary_width = 0.5e-9
dihedral_angle = 135.0
driving_force = false

[[interaction]]
materials = ["Al2O3", "Al2O3"]
friction = 0.3
damping_ratio = 0.3
[interaction.sintering]
onset_temperature = 1473.0
atomic_volume = 8.47e-30
diffusion_prefactor = 9.751
activation_enthalpy = 389e3
grain_boundary_width = 0.5e-9
dihedral_angle = 127.0
surface_energy = 1.28

[[interaction]]
materials = ["NiAl", "die_steel"]
friction = 0.0
damping_ratio = 0.3

[[interaction]]
materials = ["Al2O3", "die_steel"]
friction = 0.0
damping_ratio = 0.3

[particles.generate]
container = "die"
count = 100
relative_density = 0.63

[[particles.generate.phase]]
material = "NiAl"
volume_fraction = 0.8
size = { distribution = "lognormal", median_diameter = 10e-6, sigma_ln = 0.2, min_diameter = 7e-6, max_diameter = 14e-6 }

[[particles.generate.phase]]
material = "Al2O3"
volume_fraction = 0.2
size = { distribution = "lognormal", median_diameter = 6e-6, sigma_ln = 0.2, min_diameter = 4e-6, max_diameter = 9e-6 }

[[wall]]
name = "floor"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "die_steel"

[[wall]]
name = "punch"
type = "plane"
point = [0.0, 0.0, 1e-4]
normal = [0.0, 0.0, -1.0]
material = "die_steel"

[[wall]]
name = "die"
type = "cylinder"
point = [0.0, 0.0, 0.0]
axis = [0.0, 0.0, 1.0]
radius = 1.6e-05
material = "die_steel"
thermal_expansion = 10.7e-6


[[stage]]
name = "loading"
duration = 150.0
temperature = 293.0
walls.punch = { pressure = [0.0, 30e6], ramp_time = 100.0 }

[[stage]]
name = "heating"
duration = 300.0
temperature = [1173.0, 1673.0]
walls.punch = { pressure = 30e6 }

[[stage]]
name = "cooling"
duration = 300.0
temperature = [1673.0, 293.0]
walls.punch = { pressure = 30e6 }
)";

TEST(SinteredRandomPacking, ProbePoissonRatioIsBetweenZeroAndAHalf) {
    // Any isotropic elastic solid has -1 < nu < 1/2; a sintered skeleton of necks with consistent
    // springs (k_t/k_n = 4 G*/E* = 0.8) is not auxetic (docs/sintering.md "One elastic neck"): its
    // effective nu lies in [0, 1/2). The axial probe in the die, read as isotropic, must agree in sign.
    rig::ThreadScope two(2);
    sdem::Case c = sdem::parse_case(kSinteredPacking, "<sintered packing>", "");
    c = sdem::generate_specimen(c, false).updated_case;
    sdem::Simulation sim(c);
    double dt = sim.critical_time_step();
    for (std::size_t k = 0; k < c.stages.size(); ++k) {
        sim.begin_stage(k, sim.time());
        const double end = sim.time() + c.stages[k].duration;
        for (std::uint64_t n = 0; sim.time() < end; ++n) {
            if (n % 100 == 0) {
                sim.adapt_mass_scaling();
                dt = sim.critical_time_step();
            }
            sim.advance(std::min(dt, end - sim.time()));
        }
    }
    ASSERT_GT(sim.neck_count(), 100);
    const sdem::ElasticProbeResult r = sdem::elastic_probe(sim, dt);
    RecordProperty("poisson_ratio", fmt9(r.poisson_ratio));
    RecordProperty("young_modulus", fmt9(r.young_modulus));
    RecordProperty("poisson_axial_isotropic", fmt9(r.poisson_axial_isotropic));
    RecordProperty("isotropy", fmt9(r.isotropy));
    RecordProperty("relative_density", fmt9(sim.solid_volume() / sim.rve_volume()));
    EXPECT_TRUE(r.converged);
    EXPECT_GE(r.poisson_ratio, 0.0);
    EXPECT_LT(r.poisson_ratio, 0.5);
    EXPECT_GE(r.poisson_axial_isotropic, 0.0);
    EXPECT_LT(r.poisson_axial_isotropic, 0.5);
    EXPECT_GT(r.young_modulus, 0.0);
}

// Largest sigma_xx (tension positive) while the x1 wall of the preloaded bonded lattice lets go,
// with its pressure stepped to 0 or ramped from what it carries.
double release_peak(bool ramp, double& initial) {
    const double u0 = 1e-3 * kRadius, d = 2.0 * kRadius - u0;
    sdem::Case c = bonded_lattice_case(d);
    sdem::WallControl release;
    release.mode = sdem::WallControl::Mode::Pressure;
    release.pressure_from_current = ramp;
    c.stages.push_back(rig::stage("release", 1.0));
    c.stages[2].walls["x1"] = release;
    sdem::Simulation probe_dt(c);
    const double dt = 0.2 * probe_dt.critical_time_step();
    c.stages[2].duration = 4000 * dt;
    sdem::Simulation sim(c);
    bond(sim, dt);
    initial = sdem::rve_stress_from_contacts(sim).total.m[0][0];
    sim.begin_stage(2, sim.time());
    double peak = -1e300;
    rig::run_for(sim, 4000 * dt, dt, [&](const sdem::Simulation& s) {
        peak = std::max(peak, sdem::rve_stress_from_contacts(s).total.m[0][0]);
    });
    return peak;
}

TEST(WallRelease, RampFromTheCurrentPressureDoesNotOvershoot) {
    // Stepped to zero, the wall runs off and the lattice springs out past its free length: its
    // bonds go into tension (sigma_xx > 0). Ramped from the load it carries, the wall follows the
    // lattice down: sigma_xx stays compressive within 1 % of the initial preload.
    double initial = 0.0;
    const double ramped = release_peak(true, initial);
    ASSERT_LT(initial, 0.0);
    EXPECT_LT(ramped, 0.01 * -initial);
    double initial_step = 0.0;
    const double stepped = release_peak(false, initial_step);
    EXPECT_EQ(initial_step, initial);
    RecordProperty("ramped_peak_over_preload", fmt9(ramped / -initial));
    RecordProperty("stepped_peak_over_preload", fmt9(stepped / -initial));
    EXPECT_GT(stepped, 0.01 * -initial);
}

TEST(WallRelease, CurrentRampStartsFromTheWallsReaction) {
    const double u0 = 1e-3 * kRadius, d = 2.0 * kRadius - u0;
    sdem::Case c = bonded_lattice_case(d);
    sdem::WallControl release;
    release.mode = sdem::WallControl::Mode::Pressure;
    release.pressure_from_current = true;
    c.stages.push_back(rig::stage("release", 1.0));
    c.stages[2].walls["x1"] = release;
    sdem::Simulation sim(c);
    const double dt = 0.2 * sim.critical_time_step();
    bond(sim, dt);
    sim.begin_stage(2, sim.time());
    const sdem::Wall& w = sim.walls()[1];
    ASSERT_EQ(w.name, "x1");
    // Nine wall contacts of the lattice's u0/2 each: 9 F_H(u0/2) over the wall's area (3d)^2.
    const double e_wall = 1.0 / ((1.0 - kPoisson * kPoisson) / kYoung);
    const double f = 4.0 / 3.0 * e_wall * std::sqrt(kRadius) * std::pow(0.5 * u0, 1.5);
    EXPECT_NEAR(sim.wall_pressure_target(w), 9.0 * f / (9.0 * d * d), 1e-6 * f / (d * d));
    EXPECT_EQ(sim.wall_pressure_target(w), w.normal_force / (9.0 * d * d));
}

TEST(WallRelease, CheckpointKeepsTheRampStart) {
    // The start of a "current" ramp is taken when the stage begins; a run resumed in the middle of
    // the stage must go on with it, not with the load the wall carries at the checkpoint.
    const double u0 = 1e-3 * kRadius, d = 2.0 * kRadius - u0;
    sdem::Case c = bonded_lattice_case(d);
    sdem::WallControl release;
    release.mode = sdem::WallControl::Mode::Pressure;
    release.pressure_from_current = true;
    c.stages.push_back(rig::stage("release", 1.0));
    c.stages[2].walls["x1"] = release;
    sdem::Simulation sim(c);
    const double dt = 0.2 * sim.critical_time_step();
    bond(sim, dt);
    sim.begin_stage(2, sim.time());
    const double start = sim.walls()[1].control.pressure_start;
    ASSERT_GT(start, 0.0);
    rig::run_for(sim, 200 * dt, dt);
    ASSERT_NE(sim.walls()[1].normal_force / (9.0 * d * d), start);
    const sdem::Checkpoint cp =
        sdem::decode_checkpoint(sdem::encode_checkpoint(sim, sdem::RunnerState{}, 0), "<memory>");
    sdem::Simulation resumed(c);
    sdem::restore_simulation(resumed, cp, "<memory>");
    EXPECT_EQ(resumed.walls()[1].control.pressure_start, start);
    EXPECT_EQ(resumed.wall_pressure_target(resumed.walls()[1]), sim.wall_pressure_target(sim.walls()[1]));
}

}  // namespace
