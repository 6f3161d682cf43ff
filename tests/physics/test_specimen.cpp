// Specimen generation ([particles.generate], generate/specimen.hpp): density, isotropy and
// uniformity of small specimens in a die and in a periodic box, the upper punch at the packed
// height, determinism for a seed (whatever the thread count), a generated specimen reloaded from
// specimen.csv giving the same run, input errors, and the `generate` command.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "sinterdem/core/error.hpp"
#include "sinterdem/driver/run.hpp"
#include "sinterdem/generate/specimen.hpp"
#include "sinterdem/io/case_reader.hpp"
#include "sinterdem/io/particle_file.hpp"
#include "support/case_text.hpp"
#include "support/rig.hpp"

namespace {

namespace fs = std::filesystem;

struct Options {
    std::string container = "die";
    int count = 500;
    double density = 0.63;
    std::uint64_t seed = 1;
    double die_radius = 3.5e-5;
    double box = 1e-4;  // edge of the periodic domain (scaled by the generator)
    bool punch = true;
    bool periodic = true;
    std::string stage = "name = \"hold\"\nduration = 1e-6";
    std::string mass_scaling = "1e6";
    std::string output_lines;  // more [output] keys
};

// An 80/20 NiAl/Al2O3 mix by volume with narrower distributions than the reference powder, so
// that a specimen of a few hundred particles spans several of the coarsest grains.
std::string case_text(const Options& o) {
    std::string s = fmt::format("[simulation]\ntime_step = \"auto\"\nmass_scaling = {}\nseed = {}\n\n",
                                o.mass_scaling, o.seed) +
                    casetext::niAl() + casetext::al2o3() + casetext::rigid_steel() +
                    casetext::interaction("NiAl", "NiAl") + casetext::interaction("NiAl", "Al2O3") +
                    casetext::interaction("Al2O3", "Al2O3") + casetext::interaction("NiAl", "steel", "0.1") +
                    casetext::interaction("Al2O3", "steel", "0.1");
    s += fmt::format(R"([particles.generate]
container = "{}"
count = {}
relative_density = {}

[[particles.generate.phase]]
material = "NiAl"
volume_fraction = 0.8
size = {{ distribution = "lognormal", median_diameter = 10e-6, sigma_ln = 0.2, min_diameter = 7e-6, max_diameter = 14e-6 }}

[[particles.generate.phase]]
material = "Al2O3"
volume_fraction = 0.2
size = {{ distribution = "lognormal", median_diameter = 6e-6, sigma_ln = 0.2, min_diameter = 4e-6, max_diameter = 9e-6 }}

)",
                     o.container, o.count, o.density);
    if (o.container == "die") {
        s += casetext::floor_plane();
        if (o.punch) s += casetext::plane("punch", "[0.0, 0.0, 1.0]", "[0.0, 0.0, -1.0]");
        s += casetext::cylinder("die", "[0.0, 0.0, 0.0]", "[0.0, 0.0, 1.0]", fmt::format("{}", o.die_radius));
    } else {
        s += fmt::format(
            "[domain]\nmin = [0.0, 0.0, 0.0]\nmax = [{0}, {0}, {0}]\nperiodic = [{1}, {1}, true]\n", o.box,
            o.periodic ? "true" : "false");
    }
    s += "\n[[stage]]\n" + o.stage + "\n\n[output]\nsnapshots = \"stage_end\"\n" + o.output_lines;
    return s;
}

sdem::Case make_case(const Options& o) {
    return sdem::parse_case(case_text(o), "<specimen test>", "");
}

std::string read_text(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

fs::path fresh_dir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / fmt::format("sinterdem_specimen_{}_{}", name, ::getpid());
    fs::remove_all(d);
    return d;
}

double worst_overlap_with_die(const sdem::GeneratedSpecimen& g) {
    const sdem::Case& c = g.updated_case;
    double radius = 0, top = 0;
    for (const auto& w : c.walls) {
        if (w.type == sdem::WallConfig::Type::Cylinder) radius = w.radius;
        if (w.name == "punch") top = w.point.z;
    }
    double worst = 0.0;
    for (const auto& p : g.particles) {
        const double rho = std::hypot(p.position.x, p.position.y);
        worst = std::max({worst, (rho + p.radius - radius) / p.radius, (p.radius - p.position.z) / p.radius,
                          (p.position.z + p.radius - top) / p.radius});
    }
    return worst;
}

// Density, overlaps, phase fractions and sizes every specimen must meet.
void expect_basic_quality(const sdem::GeneratedSpecimen& g, const Options& o) {
    const nlohmann::json& q = g.quality;
    ASSERT_EQ(g.particles.size(), static_cast<std::size_t>(o.count));
    for (std::size_t i = 0; i < g.particles.size(); ++i)
        ASSERT_EQ(g.particles[i].id, static_cast<std::int64_t>(i));
    EXPECT_NEAR(q["relative_density"].get<double>(), o.density, 1e-9);
    EXPECT_LT(q["overlap"]["max"].get<double>(), 1e-3);
    EXPECT_TRUE(q["generation"]["forces_balanced"].get<bool>());
    EXPECT_FALSE(q["generation"]["jammed"].get<bool>());
    for (const char* m : {"NiAl", "Al2O3"}) {
        const auto& p = q["phases"][m];
        EXPECT_NEAR(p["volume_fraction"].get<double>(), p["target_volume_fraction"].get<double>(), 0.01) << m;
        EXPECT_NEAR(p["d50_relative_error"].get<double>(), 0.0, 0.05) << m;
    }
}

TEST(Specimen, DieSpecimenHasTheTargetDensityWithThePunchAtThePackedHeight) {
    rig::ThreadScope threads(1);
    // A die five coarse grains wide packs looser than the bulk (0.63 would jam: see below).
    Options o;
    o.density = 0.58;
    const sdem::Case c = make_case(o);
    const sdem::GeneratedSpecimen g = sdem::generate_specimen(c, false);
    expect_basic_quality(g, o);
    const nlohmann::json& q = g.quality;

    // The punch sits at the height at which the solid fills the die to the target density; the
    // floor and the die stay; the particles are inside.
    const double height = q["die"]["height"].get<double>();
    EXPECT_NEAR(q["solid_volume"].get<double>() / (sdem::kPi * o.die_radius * o.die_radius * height),
                o.density, 1e-12);
    const sdem::Case& u = g.updated_case;
    EXPECT_FALSE(u.particles.generate.has_value());
    EXPECT_EQ(u.particles.records.size(), g.particles.size());
    EXPECT_DOUBLE_EQ(u.walls[1].point.z, height);
    EXPECT_EQ(u.walls[0].point.z, 0.0);
    EXPECT_EQ(u.walls[2].radius, o.die_radius);
    EXPECT_LT(worst_overlap_with_die(g), 1e-3);

    // Isotropy and uniformity, within what 500 particles in a die 5 coarse grains wide allow.
    EXPECT_LT(q["fabric"]["max_deviation"].get<double>(), 0.04);
    EXPECT_LT(q["phase_slabs"]["max_deviation"].get<double>(), 0.03);
    EXPECT_GT(q["coordination_number"].get<double>(), 2.0);
}

TEST(Specimen, BoxSpecimenIsDenseIsotropicAndUniform) {
    rig::ThreadScope threads(1);
    Options o;
    o.container = "box";
    o.count = 800;
    const sdem::Case c = make_case(o);
    const sdem::GeneratedSpecimen g = sdem::generate_specimen(c, false);
    expect_basic_quality(g, o);
    const nlohmann::json& q = g.quality;
    // The domain is scaled isotropically to the volume of the target density.
    const sdem::Vec3 len = g.updated_case.domain.max - g.updated_case.domain.min;
    EXPECT_NEAR(len.x / len.z, 1.0, 1e-12);
    EXPECT_NEAR(len.y / len.z, 1.0, 1e-12);
    EXPECT_NEAR(q["solid_volume"].get<double>() / (len.x * len.y * len.z), o.density, 1e-12);
    for (const auto& p : g.particles)
        for (int k = 0; k < 3; ++k) {
            EXPECT_GE(p.position[k], g.updated_case.domain.min[k]);
            EXPECT_LT(p.position[k], g.updated_case.domain.max[k]);
        }
    EXPECT_LT(q["fabric"]["max_deviation"].get<double>(), 0.03);
    EXPECT_LT(q["phase_slabs"]["max_deviation"].get<double>(), 0.03);
    EXPECT_GT(q["coordination_number"].get<double>(), 2.0);
}

TEST(Specimen, OverDenseRequestJamsAndSaysSo) {
    rig::ThreadScope threads(1);
    Options o;
    o.count = 300;
    o.die_radius = 3e-5;
    o.density = 0.66;
    const sdem::GeneratedSpecimen g = sdem::generate_specimen(make_case(o), false);
    EXPECT_NEAR(g.quality["relative_density"].get<double>(), 0.66, 1e-9);
    EXPECT_TRUE(g.quality["generation"]["jammed"].get<bool>());
    EXPECT_GT(g.quality["overlap"]["max"].get<double>(), 1e-4);
}

TEST(Specimen, GenerationIsDeterministicForASeedWhateverTheThreads) {
    Options o;
    o.count = 300;
    o.die_radius = 3e-5;
    o.density = 0.55;
    const sdem::Case c = make_case(o);
    sdem::GeneratedSpecimen a, b;
    {
        rig::ThreadScope threads(1);
        a = sdem::generate_specimen(c, false);
        b = sdem::generate_specimen(c, false);
    }
    ASSERT_EQ(a.particles.size(), b.particles.size());
    for (std::size_t i = 0; i < a.particles.size(); ++i) {
        EXPECT_EQ(a.particles[i].material, b.particles[i].material);
        EXPECT_EQ(a.particles[i].radius, b.particles[i].radius);
        EXPECT_EQ(a.particles[i].position.x, b.particles[i].position.x);
        EXPECT_EQ(a.particles[i].position.y, b.particles[i].position.y);
        EXPECT_EQ(a.particles[i].position.z, b.particles[i].position.z);
    }
    EXPECT_EQ(sdem::specimen_csv(a.particles), sdem::specimen_csv(b.particles));

    Options other = o;
    other.seed = 2;
    rig::ThreadScope threads(1);
    EXPECT_NE(sdem::specimen_csv(a.particles),
              sdem::specimen_csv(sdem::generate_specimen(make_case(other), false).particles));

    // One thread or two: the same bits. A loose specimen (few steps), because two threads on a
    // busy machine stall at every parallel loop's barrier.
    Options loose = o;
    loose.count = 200;
    loose.die_radius = 2.5e-5;
    loose.density = 0.45;
    const sdem::Case lc = make_case(loose);
    const std::string one = sdem::specimen_csv(sdem::generate_specimen(lc, false).particles);
    rig::ThreadScope two(2);
    EXPECT_EQ(one, sdem::specimen_csv(sdem::generate_specimen(lc, false).particles));
}

TEST(Specimen, ReloadedSpecimenGivesTheSameRun) {
    rig::ThreadScope threads(1);
    Options o;
    o.count = 300;
    o.die_radius = 3e-5;
    o.density = 0.55;
    // A short pressing stage with friction, so that the run depends on every particle.
    o.stage = "name = \"press\"\nduration = 2e-5\nwalls.punch = { pressure = [0.0, 5e6] }";
    const sdem::Case c = make_case(o);

    const fs::path generated = fresh_dir("generated"), reloaded = fresh_dir("reloaded");
    sdem::RunOptions ro;
    ro.quiet = true;
    ro.out_dir = generated.string();
    ASSERT_EQ(sdem::run_case(c, ro), sdem::kExitOk);
    for (const char* f : {"specimen.csv", "specimen.vtu", "summary.json", "history.csv", "case.toml"})
        EXPECT_TRUE(fs::exists(generated / f)) << f;
    const nlohmann::json summary = nlohmann::json::parse(read_text(generated / "summary.json"));
    ASSERT_TRUE(summary.contains("specimen"));
    EXPECT_NEAR(summary["specimen"]["relative_density"].get<double>(), o.density, 1e-9);

    // The same case with the particles of specimen.csv (and the punch where the generator put
    // it, as the run folder's case.toml has it).
    sdem::Case again = sdem::generate_specimen(c, false).updated_case;
    again.particles.records = sdem::read_particle_file((generated / "specimen.csv").string());
    ASSERT_EQ(again.particles.records.size(), static_cast<std::size_t>(o.count));
    ro.out_dir = reloaded.string();
    ASSERT_EQ(sdem::run_case(again, ro), sdem::kExitOk);
    EXPECT_EQ(read_text(generated / "history.csv"), read_text(reloaded / "history.csv"));
    EXPECT_EQ(read_text(generated / "snapshots/press/particles.csv"),
              read_text(reloaded / "snapshots/press/particles.csv"));

    // The run folder's case.toml runs the specimen from specimen.csv.
    const sdem::Case resolved = sdem::read_case((generated / "case.toml").string());
    EXPECT_FALSE(resolved.particles.generate.has_value());
    EXPECT_EQ(fs::path(resolved.particles.file).filename(), "specimen.csv");
    EXPECT_EQ(resolved.particles.records.size(), static_cast<std::size_t>(o.count));
    EXPECT_DOUBLE_EQ(resolved.walls[1].point.z, again.walls[1].point.z);
    fs::remove_all(generated);
    fs::remove_all(reloaded);
}

TEST(Specimen, ResolvedCaseRerunsToTheSameResults) {
    // A generated specimen pressed with the automatic time step and mass scaling, then its run
    // folder's case.toml run into another folder: the same model, so the same outputs to the byte.
    // The press lasts long enough for the punch to reach the loose packing, so that the masses
    // (one fixed factor instead of the adapted per-particle ones) change the outputs.
    Options o;
    o.count = 150;
    o.die_radius = 2.2e-5;
    o.density = 0.5;
    o.mass_scaling = "\"auto\"";
    o.stage =
        "name = \"press\"\nduration = 5e-5\nwalls.punch = { pressure = [0.0, 5e6] }\n\n[[stage]]\n"
        "name = \"release\"\nduration = 2.5e-5\nwalls.punch = { pressure = [5e6, 0.0] }";
    o.output_lines = "track = [0, 7]\ntrack_every = 5\nhistory_every = 5e-6\n";
    const fs::path dir = fresh_dir("rerun"), first = dir / "first", second = dir / "second";
    fs::create_directories(dir);
    std::ofstream(dir / "case.toml") << case_text(o);
    const auto run = [](const fs::path& c, const fs::path& out) {
        const std::string cmd = fmt::format("OMP_NUM_THREADS=1 '{}' run '{}' --out '{}' --quiet",
                                            SINTERDEM_BINARY, c.string(), out.string());
        return std::system(cmd.c_str());
    };
    ASSERT_EQ(run(dir / "case.toml", first), 0);
    // "auto" stays "auto"; the specimen is named relative to the folder.
    const sdem::Case resolved = sdem::read_case((first / "case.toml").string());
    EXPECT_FALSE(resolved.simulation.mass_scaling.has_value());
    EXPECT_FALSE(resolved.simulation.time_step.has_value());
    EXPECT_NE(read_text(first / "case.toml").find("file = 'specimen.csv'"), std::string::npos);
    EXPECT_EQ(fs::path(resolved.particles.file), fs::absolute(first / "specimen.csv").lexically_normal());
    ASSERT_EQ(run(first / "case.toml", second), 0);
    for (const char* f :
         {"history.csv", "track.csv", "snapshots/press/particles.csv", "snapshots/press/necks.csv",
          "snapshots/release/particles.csv", "snapshots/release/necks.csv"}) {
        ASSERT_TRUE(fs::exists(first / f)) << f;
        EXPECT_TRUE(read_text(first / f) == read_text(second / f)) << f << " differs";
    }
    const auto a = nlohmann::json::parse(read_text(first / "summary.json"));
    const auto b = nlohmann::json::parse(read_text(second / "summary.json"));
    EXPECT_EQ(a["snapshots"], b["snapshots"]);
    EXPECT_EQ(a["mass_scaling"], b["mass_scaling"]);
    EXPECT_EQ(b["mass_scaling_mode"], "auto");
    fs::remove_all(dir);
}

TEST(Specimen, CasesThatCannotHoldTheSpecimenAreInputErrors) {
    Options no_punch;
    no_punch.punch = false;
    EXPECT_THROW(sdem::generate_specimen(make_case(no_punch), false), sdem::InputError);
    Options walled_box;
    walled_box.container = "box";
    walled_box.periodic = false;
    EXPECT_THROW(sdem::generate_specimen(make_case(walled_box), false), sdem::InputError);
    Options too_wide;  // 20 particles in a wide die: a layer thinner than one grain
    too_wide.count = 20;
    too_wide.die_radius = 1e-4;
    EXPECT_THROW(sdem::generate_specimen(make_case(too_wide), false), sdem::InputError);
}

TEST(Specimen, GenerateCommandWritesTheSpecimenAndGuardsTheFolder) {
    const fs::path dir = fresh_dir("cli"), out = dir / "out";
    fs::create_directories(dir);
    Options o;
    o.count = 200;
    o.die_radius = 2.5e-5;
    {
        std::ofstream f(dir / "case.toml");
        f << case_text(o);
    }
    const std::string cmd = fmt::format("OMP_NUM_THREADS=1 '{}' generate '{}' --out '{}' --quiet",
                                        SINTERDEM_BINARY, (dir / "case.toml").string(), out.string());
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    for (const char* f : {"specimen.csv", "specimen.vtu", "summary.json", "case.toml"})
        EXPECT_TRUE(fs::exists(out / f)) << f;
    const auto records = sdem::read_particle_file((out / "specimen.csv").string());
    EXPECT_EQ(records.size(), 200u);
    const nlohmann::json summary = nlohmann::json::parse(read_text(out / "summary.json"));
    EXPECT_EQ(summary["specimen"]["count"].get<int>(), 200);
    EXPECT_NE(read_text(out / "specimen.vtu").find("<VTKFile"), std::string::npos);
    // The folder now holds results: refused (exit 2) unless --force.
    const int refused = std::system((cmd + " 2>/dev/null").c_str());
    EXPECT_EQ(WEXITSTATUS(refused), sdem::kExitInput);
    EXPECT_EQ(std::system((cmd + " --force").c_str()), 0);
    fs::remove_all(dir);
}

}  // namespace
