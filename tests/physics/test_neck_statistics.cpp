// Which necks the neck statistics count (analysis/neck_population.hpp, summary.json
// "neck_stress_active", necks.csv "population"): a chain of three spheres whose two necks have
// different equilibrium radii, run through the runner, so that at the end of the hold one neck has
// stopped at a_max (Eq. 8) and the other is still growing; after cooling below the onset both are
// bonds.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "sinterdem/analysis/neck_population.hpp"
#include "sinterdem/contact/sintering.hpp"
#include "sinterdem/core/constants.hpp"
#include "sinterdem/core/error.hpp"
#include "sinterdem/driver/run.hpp"
#include "sinterdem/engine/simulation.hpp"
#include "sinterdem/io/case_reader.hpp"
#include "sinterdem/io/particle_file.hpp"
#include "support/command.hpp"
#include "support/rig.hpp"

namespace {

namespace fs = std::filesystem;

constexpr double kR = 5e-6;
constexpr double kHold = 3500.0;

sdem::SinteringConfig sintering(double dihedral) {
    sdem::SinteringConfig s = rig::table1_nial_nial();
    s.onset_temperature = 1273.0;
    s.dihedral_angle = dihedral;
    return s;
}

// Particles 1 and 2 (NiAl) sinter with Psi = 34°: a_max = 0.292 r, reached in about 2500 s from
// a0 = 0.2 r (as Sintering.NeckStopsAtTheEquilibriumRadius). Particles 2 and 3 (NiAl and "B", the
// same solid) sinter with Psi = 147°: a_max = 0.956 r, far from reached. Hold at 1400 °C, then 10 s
// at 1000 K, below the onset.
sdem::Case chain() {
    sdem::Case c = rig::base_case(kHold);
    c.stages[0].name = "hold";
    c.stages[0].temperature_start = c.stages[0].temperature_end = 1673.0;
    c.stages.push_back(rig::stage("cool", 10.0, 1000.0));
    c.output.snapshots = true;
    c.output.history_every = kHold;
    for (const char* m : {"NiAl", "B"}) c.materials.push_back(rig::material(m, 5910.0, 183e9, 0.34));
    auto aa = rig::restitution("NiAl", "NiAl", 0.5, 0.3);
    aa.sintering = sintering(34.0);
    auto ab = rig::restitution("NiAl", "B", 0.5, 0.3);
    ab.sintering = sintering(147.0);
    c.interactions = {aa, ab, rig::restitution("B", "B", 0.5, 0.3)};
    const double a0 = 0.2 * kR, u0 = a0 * a0 / (2.0 * kR);  // a^2 = 4 R* u, R* = r/2
    c.particles.records.push_back(rig::particle(1, "NiAl", {0, 0, 0}, kR));
    c.particles.records.push_back(rig::particle(2, "NiAl", {2.0 * kR - u0, 0, 0}, kR));
    c.particles.records.push_back(rig::particle(3, "B", {4.0 * kR - 2.0 * u0, 0, 0}, kR));
    c.simulation.mass_scaling = std::nullopt;  // "auto", following the given step
    c.simulation.time_step = kHold / 2e4;
    return c;
}

std::string read_text(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

// The values of the DataArray NAME of a .vtu file's text, in order.
std::vector<long> vtu_integers(const std::string& vtu, const std::string& name) {
    const auto at = vtu.find("Name=\"" + name + "\"");
    if (at == std::string::npos) return {};
    const auto begin = vtu.find('>', at) + 1, end = vtu.find("</DataArray>", begin);
    std::istringstream in(vtu.substr(begin, end - begin));
    std::vector<long> v;
    for (long x; in >> x;) v.push_back(x);
    return v;
}

// necks.vtu's population, one cell per row of necks.csv in the same order: 1 active, 2
// equilibrium, 3 bond.
void expect_vtu_population_as_csv(const fs::path& snapshot) {
    const auto rows = cmd::read_csv(snapshot / "necks.csv");
    const std::vector<long> codes = vtu_integers(read_text(snapshot / "necks.vtu"), "population");
    ASSERT_EQ(codes.size(), rows.size()) << snapshot;
    const std::map<std::string, long> code_of{{"active", 1}, {"equilibrium", 2}, {"bond", 3}};
    for (std::size_t k = 0; k < rows.size(); ++k)
        EXPECT_EQ(codes[k], code_of.at(rows[k].at("population"))) << k;
}

TEST(NeckStatistics, ActiveNecksAreThoseBelowTheirEquilibriumRadius) {
    const fs::path out = fs::temp_directory_path() / ("sinterdem_necks_" + std::to_string(::getpid()));
    fs::remove_all(out);
    rig::ThreadScope one(1);
    sdem::RunOptions o;
    o.quiet = true;
    o.out_dir = out.string();
    ASSERT_EQ(sdem::run_case(chain(), o), sdem::kExitOk);

    const auto summary = nlohmann::json::parse(read_text(out / "summary.json"));
    const auto& hold = summary["snapshots"]["hold"];
    const auto& cool = summary["snapshots"]["cool"];
    // Both populations are reported; the paper's one (active) holds the Psi = 147° neck only.
    EXPECT_EQ(hold["neck_stress"]["total"]["count"], 2);
    EXPECT_EQ(hold["neck_stress_active"]["total"]["count"], 1);
    EXPECT_EQ(cool["neck_stress"]["total"]["count"], 2);
    EXPECT_EQ(cool["neck_stress_active"]["total"]["count"], 0);
    EXPECT_TRUE(cool["neck_stress_active"]["sintering"]["mean"].is_null());

    const auto hold_rows = cmd::read_csv(out / "snapshots/hold/necks.csv");
    ASSERT_EQ(hold_rows.size(), 2u);
    std::map<std::string, std::map<std::string, std::string>> by_pair;
    for (const auto& r : hold_rows) by_pair[r.at("i") + "-" + r.at("j")] = r;
    const auto& aa = by_pair.count("1-2") ? by_pair["1-2"] : by_pair["2-1"];
    const auto& ab = by_pair.count("2-3") ? by_pair["2-3"] : by_pair["3-2"];
    ASSERT_FALSE(aa.empty());
    ASSERT_FALSE(ab.empty());
    EXPECT_EQ(aa.at("population"), "equilibrium");
    EXPECT_EQ(ab.at("population"), "active");
    // The equilibrium neck sits at a_max = r sin(17°) (no thermal expansion: r = r0); the active one below
    // its own a_max, and its stresses are the active statistics (one neck: mean = min = max = p01 = p99).
    EXPECT_NEAR(std::stod(aa.at("neck_radius")) / (kR * std::sin(17.0 * sdem::kPi / 180.0)), 1.0, 1e-12);
    EXPECT_LT(std::stod(ab.at("neck_radius")), kR * std::sin(73.5 * sdem::kPi / 180.0));
    EXPECT_GT(std::stod(ab.at("neck_radius")), 0.2 * kR);
    for (const char* part : {"total", "sintering", "viscoelastic"}) {
        const char* column = std::string(part) == "total"       ? "sigma_total"
                             : std::string(part) == "sintering" ? "sigma_sint"
                                                                : "sigma_ve";
        const auto& s = hold["neck_stress_active"][part];
        const double v = std::stod(ab.at(column));
        for (const char* q : {"mean", "min", "max", "p01", "p99"})
            EXPECT_NEAR(s[q].get<double>(), v, 1e-9 * std::abs(v) + 1e-300) << part << " " << q;
        EXPECT_EQ(s["std"].get<double>(), 0.0);
    }
    // The equilibrium neck carries no sintering force, the active one does.
    EXPECT_EQ(std::stod(aa.at("sigma_sint")), 0.0);
    EXPECT_GT(std::stod(ab.at("sigma_sint")), 0.0);

    for (const auto& r : cmd::read_csv(out / "snapshots/cool/necks.csv"))
        EXPECT_EQ(r.at("population"), "bond");
    expect_vtu_population_as_csv(out / "snapshots/hold");
    expect_vtu_population_as_csv(out / "snapshots/cool");
    fs::remove_all(out);
}

TEST(NeckStatistics, ResolvedCaseWithTheNeckKeysRerunsToTheSameResults) {
    // The chain with every neck key away from its default (the Hertz neck on one pair, Eq. 7's r_min
    // on the other, a 20 K activation ramp) and a stage measured on the specimen's own volume, at
    // the automatic mass scaling: the run folder's case.toml, run again, gives the same outputs to
    // the byte (a key the writer dropped would run the default instead).
    sdem::Case c = chain();
    c.interactions[0].sintering->neck_elasticity = sdem::NeckElasticity::Hertz;
    c.interactions[1].sintering->driving_force_radius = sdem::SinteringConfig::DrivingForceRadius::Min;
    for (auto& ic : c.interactions)
        if (ic.sintering) ic.sintering->activation_range = 20.0;
    c.stages[0].temperature_start = 1263.0;  // up through the onset
    c.stages[1].rve = sdem::StageConfig::Rve::Specimen;
    ASSERT_FALSE(c.simulation.mass_scaling.has_value());
    const fs::path dir = fs::temp_directory_path() / ("sinterdem_necks_rerun_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    {
        std::ofstream f(dir / "p.csv");
        f << "id,material,x,y,z,radius\n";
        for (const auto& r : c.particles.records)
            f << fmt::format("{},{},{},{},{},{}\n", r.id, r.material, r.position.x, r.position.y,
                             r.position.z, r.radius);
    }
    c.particles.file = (dir / "p.csv").string();
    c.particles.records = sdem::read_particle_file(c.particles.file);
    rig::ThreadScope one(1);
    sdem::RunOptions o;
    o.quiet = true;
    o.out_dir = (dir / "first").string();
    ASSERT_EQ(sdem::run_case(c, o), sdem::kExitOk);
    const sdem::Case resolved = sdem::read_case((dir / "first" / "case.toml").string());
    EXPECT_FALSE(resolved.simulation.mass_scaling.has_value());
    EXPECT_EQ(resolved.interactions[0].sintering->neck_elasticity, sdem::NeckElasticity::Hertz);
    EXPECT_EQ(resolved.interactions[1].sintering->driving_force_radius,
              sdem::SinteringConfig::DrivingForceRadius::Min);
    EXPECT_EQ(resolved.interactions[1].sintering->activation_range, 20.0);
    EXPECT_EQ(resolved.stages[1].rve, sdem::StageConfig::Rve::Specimen);
    o.out_dir = (dir / "second").string();
    ASSERT_EQ(sdem::run_case(resolved, o), sdem::kExitOk);
    for (const char* f :
         {"history.csv", "snapshots/hold/necks.csv", "snapshots/hold/particles.csv",
          "snapshots/cool/necks.csv", "snapshots/cool/particles.csv", "snapshots/cool/necks.vtu"})
        EXPECT_TRUE(read_text(dir / "first" / f) == read_text(dir / "second" / f)) << f << " differs";
    const auto a = nlohmann::json::parse(read_text(dir / "first" / "summary.json"));
    const auto b = nlohmann::json::parse(read_text(dir / "second" / "summary.json"));
    EXPECT_EQ(a["snapshots"], b["snapshots"]);
    EXPECT_EQ(a["mass_scaling"], b["mass_scaling"]);
    fs::remove_all(dir);
}

}  // namespace
