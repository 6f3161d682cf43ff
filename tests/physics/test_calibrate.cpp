// `sinterdem calibrate`: known parameters are recovered from targets of their own closed form,
// the cache makes a resumed calibration repeat no run, runs at once give the same outputs as one
// at a time, trade-offs are flagged, bad specs exit 2.
//
// The case: two spheres in free fall, no contact, under gravity g for t; the kinetic energy is
// 0.5 (m_a + m_b) g^2 t^2 exactly (explicit integration of a constant force), and the history's
// temperature follows the stage's linear ramp, so each target is a smooth closed form of the
// fitted keys.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <fmt/format.h>

#include "support/command.hpp"

namespace {

namespace fs = std::filesystem;

constexpr double kRadius = 1e-3, kDensityA = 1000.0, kGravity = 10.0;

double volume() {
    return 4.0 / 3.0 * std::numbers::pi * kRadius * kRadius * kRadius;
}
double kinetic_energy(double density_b, double t) {
    return 0.5 * (kDensityA + density_b) * volume() * kGravity * kGravity * t * t;
}

class Calibrate : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() / ("sinterdem_calibrate_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        std::ofstream(dir_ / "p.csv") << "id,material,x,y,z,radius\n1,a,0,0,0.1,1e-3\n2,b,0.01,0,0.1,1e-3\n";
        std::string text = "[simulation]\ntime_step = 1e-4\ngravity = [0.0, 0.0, -10.0]\n\n";
        for (const char* m : {"a", "b"})
            text += fmt::format(
                "[[material]]\nname = \"{}\"\ndensity = {}\nyoung_modulus = 2e9\npoisson_ratio = 0.3\n\n", m,
                "1000.0");
        for (const char* pair : {"\"a\", \"a\"", "\"a\", \"b\"", "\"b\", \"b\""})
            text +=
                fmt::format("[[interaction]]\nmaterials = [{}]\nfriction = 0.3\nrestitution = 0.5\n\n", pair);
        text +=
            "[particles]\nfile = \"p.csv\"\n\n[[stage]]\nname = \"fall\"\nduration = 0.01\n"
            "temperature = [300.0, 300.0]\n\n[output]\nsnapshots = \"none\"\n";
        std::ofstream(dir_ / "case.toml") << text;
    }
    void TearDown() override { fs::remove_all(dir_); }

    cmd::Result calibrate(const std::string& spec, const std::string& extra = "") {
        return calibrate_into(out(), spec, extra);
    }
    cmd::Result calibrate_into(const fs::path& out, const std::string& spec, const std::string& extra) {
        std::ofstream(dir_ / "calib.toml") << spec;
        return cmd::sinterdem("calibrate " + (dir_ / "case.toml").string() + " --spec " +
                              (dir_ / "calib.toml").string() + " --out " + out.string() + " --threads 1 " +
                              extra);
    }
    fs::path out() const { return dir_ / "cal"; }
    int cached_runs(const fs::path& out) const {
        int n = 0;
        for (const auto& e : fs::directory_iterator(out / "runs")) n += e.path().extension() == ".json";
        return n;
    }
    int cached_runs() const { return cached_runs(out()); }
    fs::path dir_;
};

const std::string kDensity =
    "[[parameter]]\nkey = \"material.b.density\"\nmin = 100.0\nmax = 30000.0\nscale = \"log\"\n\n";
const std::string kTemperature =
    "[[parameter]]\nkey = \"stage.fall.temperature.1\"\nmin = 250.0\nmax = 2000.0\n\n";
const std::string kFast = "[optimizer]\nxtol = 1e-3\nsensitivity = false\n";

// The start (1000 kg/m^3, the case's value) is a third of the truth (3000); the target is the
// kinetic energy curve of the truth, as a CSV file.
TEST_F(Calibrate, OneParameterRecoveredFromACurve) {
    std::ofstream curve(dir_ / "ke.csv");
    curve << "time,value\n";
    for (int k = 1; k <= 5; ++k)
        curve << fmt::format("{},{}\n", 0.002 * k, kinetic_energy(3000.0, 0.002 * k));
    curve.close();
    const cmd::Result r =
        calibrate(kDensity + "[[target]]\ncolumn = \"kinetic_energy\"\nfile = \"ke.csv\"\n\n" + kFast,
                  "--budget 25 --quiet");
    const int want = cmd::system_python_has_matplotlib() ? 0 : 1;
    ASSERT_EQ(r.code, want) << r.output;
    const auto rows = cmd::read_csv(out() / "calibration.csv");
    ASSERT_FALSE(rows.empty());
    EXPECT_DOUBLE_EQ(std::stod(rows[0].at("material.b.density")), 1000.0);  // the case's value first
    double best = 1e300, fitted = 0.0;
    for (const auto& row : rows)
        if (std::stod(row.at("objective")) < best) {
            best = std::stod(row.at("objective"));
            fitted = std::stod(row.at("material.b.density"));
        }
    EXPECT_NEAR(fitted, 3000.0, 0.02 * 3000.0);
    // best.toml is the best run's resolved case: it carries the fitted value.
    EXPECT_NE(cmd::read_text(out() / "best.toml").find("--set material.b.density="), std::string::npos);
    EXPECT_NE(cmd::read_text(out() / "calibration.md").find("material.b.density"), std::string::npos);
    if (want == 0) {
        for (const char* plot : {"calibration_objective.png", "calibration_target_1.png"})
            EXPECT_TRUE(fs::exists(out() / "plots" / plot)) << plot;
    }
}

// Two parameters, each a factor 3 from the truth (density 1000 -> 3000, end temperature 300 ->
// 900); then the same calibration resumed repeats no run.
TEST_F(Calibrate, TwoParametersRecoveredAndResumeRepeatsNoRun) {
    const std::string spec = kDensity + kTemperature +
                             fmt::format(
                                 "[[target]]\ncolumn = \"kinetic_energy\"\ntime = 0.01\nvalue = {:.17g}\n\n"
                                 "[[target]]\ncolumn = \"temperature\"\ntime = 0.01\nvalue = 900.0\n\n",
                                 kinetic_energy(3000.0, 0.01)) +
                             "[optimizer]\nxtol = 1e-3\n";
    const int want = cmd::system_python_has_matplotlib() ? 0 : 1;
    const cmd::Result r = calibrate(spec, "--budget 30 --quiet");
    ASSERT_EQ(r.code, want) << r.output;
    const auto rows = cmd::read_csv(out() / "calibration.csv");
    double best = 1e300, density = 0.0, temperature = 0.0;
    for (const auto& row : rows)
        if (row.at("phase") != "sensitivity" && std::stod(row.at("objective")) < best) {
            best = std::stod(row.at("objective"));
            density = std::stod(row.at("material.b.density"));
            temperature = std::stod(row.at("stage.fall.temperature.1"));
        }
    EXPECT_NEAR(density, 3000.0, 0.02 * 3000.0);
    EXPECT_NEAR(temperature, 900.0, 0.02 * 900.0);
    // Independent effects: no trade-off warning; the sensitivity table is there.
    EXPECT_EQ(r.output.find("trade off"), std::string::npos) << r.output;
    EXPECT_NE(cmd::read_text(out() / "calibration.md").find("Sensitivity at the optimum"), std::string::npos);

    const int runs = cached_runs();
    EXPECT_EQ(runs, static_cast<int>(rows.size()));
    // The folder holds a calibration: refused without --resume or --force.
    const cmd::Result refused = calibrate(spec, "--budget 30 --quiet");
    EXPECT_EQ(refused.code, 2);
    EXPECT_NE(refused.output.find("--resume"), std::string::npos) << refused.output;
    const cmd::Result again = calibrate(spec, "--budget 30 --resume");
    ASSERT_EQ(again.code, want) << again.output;
    EXPECT_EQ(again.output.find("-> "), std::string::npos) << again.output;  // no run started
    EXPECT_EQ(cached_runs(), runs);
    EXPECT_NE(cmd::read_text(out() / "calibration.md").find("(0 new this time"), std::string::npos);
    EXPECT_EQ(cmd::read_csv(out() / "calibration.csv").size(), rows.size());

    // A kill after the last run but before its record: only that run is done again, continued
    // from its own checkpoint.
    fs::remove(out() / (rows.back().at("folder") + ".json"));
    const cmd::Result killed = calibrate(spec, "--budget 30 --resume");
    ASSERT_EQ(killed.code, want) << killed.output;
    EXPECT_NE(killed.output.find("resumed) -> "), std::string::npos) << killed.output;
    EXPECT_EQ(killed.output.find("-> "), killed.output.rfind("-> ")) << killed.output;  // one run
    EXPECT_EQ(cached_runs(), runs);
}

// Two runs at once (DIRECT-L's and BOBYQA's first points, the sensitivity runs) write the same
// table, best case and report as one at a time, run no point that the optimizer does not ask
// for, and a resumed calibration repeats no run.
TEST_F(Calibrate, RunsAtOnceGiveTheSameOutputsAsOneAtATime) {
    const std::string spec = kDensity + kTemperature +
                             fmt::format(
                                 "[[target]]\ncolumn = \"kinetic_energy\"\ntime = 0.01\nvalue = {:.17g}\n\n"
                                 "[[target]]\ncolumn = \"temperature\"\ntime = 0.01\nvalue = 900.0\n\n",
                                 kinetic_energy(3000.0, 0.01)) +
                             "[optimizer]\nmethod = \"global\"\nxtol = 1e-3\n";
    const int want = cmd::system_python_has_matplotlib() ? 0 : 1;
    const fs::path one = dir_ / "one", two = dir_ / "two";
    const cmd::Result a = calibrate_into(one, spec, "--budget 14 --jobs 1");
    ASSERT_EQ(a.code, want) << a.output;
    const cmd::Result b = calibrate_into(two, spec, "--budget 14 --jobs 2");
    ASSERT_EQ(b.code, want) << b.output;
    for (const char* file : {"calibration.csv", "best.toml", "calibration.md"}) {
        EXPECT_FALSE(cmd::read_text(one / file).empty()) << file;
        EXPECT_EQ(cmd::read_text(one / file), cmd::read_text(two / file)) << file;
    }
    const auto rows = cmd::read_csv(two / "calibration.csv");
    ASSERT_GT(rows.size(), 10u);  // 7 global, 7 local (less any point asked twice), 2 sensitivity
    EXPECT_EQ(cached_runs(two), static_cast<int>(rows.size()));
    EXPECT_EQ(cached_runs(one), static_cast<int>(rows.size()));

    const cmd::Result again = calibrate_into(two, spec, "--budget 14 --jobs 2 --resume");
    ASSERT_EQ(again.code, want) << again.output;
    EXPECT_EQ(again.output.find("-> "), std::string::npos) << again.output;  // no run started
    EXPECT_EQ(cached_runs(two), static_cast<int>(rows.size()));
    EXPECT_EQ(cmd::read_text(one / "calibration.csv"), cmd::read_text(two / "calibration.csv"));
    EXPECT_NE(cmd::read_text(two / "calibration.md").find("(0 new this time"), std::string::npos);
}

// Density and gravity enter the kinetic energy only as m g^2: the targets fix their combination,
// and the tool says so.
TEST_F(Calibrate, TradeOffIsFlagged) {
    const std::string spec =
        kDensity + "[[parameter]]\nkey = \"simulation.gravity.2\"\nmin = -30.0\nmax = -3.0\n\n" +
        fmt::format("[[target]]\ncolumn = \"kinetic_energy\"\ntime = 0.01\nvalue = {:.17g}\n\n",
                    kinetic_energy(3000.0, 0.01));
    const cmd::Result r = calibrate(spec, "--budget 6");
    EXPECT_EQ(r.code, cmd::system_python_has_matplotlib() ? 0 : 1) << r.output;
    EXPECT_NE(r.output.find("material.b.density and simulation.gravity.2 trade off"), std::string::npos)
        << r.output;
    EXPECT_NE(cmd::read_text(out() / "calibration.md").find("WARNING"), std::string::npos);
}

TEST_F(Calibrate, BadSpecsExitTwoNamingTheCulpritBeforeAnyRun) {
    const std::string target = "[[target]]\ncolumn = \"temperature\"\ntime = 0.01\nvalue = 900.0\n";
    struct Case {
        std::string spec, expect;
    };
    std::ofstream(dir_ / "bad.csv") << "time,value\n0.001,1.0\n0.002,x\n";
    const Case cases[] = {
        {"[[parameter]]\nkey = \"material.b.densty\"\nmin = 1.0\nmax = 2.0\n" + target, "densty"},
        {"[[parameter]]\nkey = \"material.c.density\"\nmin = 1.0\nmax = 2.0\n" + target,
         "no [[material]] is named 'c'"},
        {"[[parameter]]\nkey = \"material.b.density\"\nmin = 2.0\nmax = 2.0\n" + target,
         "expected min < max"},
        {"[[parameter]]\nkey = \"material.b.density\"\nmin = -1.0\nmax = 2.0\nscale = \"log\"\n" + target,
         "min > 0"},
        {kDensity + "[[target]]\ncolumn = \"densty\"\ntime = 0.01\nvalue = 1.0\n", "no column 'densty'"},
        {kDensity + "[[target]]\ncolumn = \"temperature\"\ntime = 1.0\nvalue = 1.0\n", "the runs end at"},
        {kDensity + "[[target]]\ncolumn = \"temperature\"\nfile = \"bad.csv\"\n", "bad.csv:3"},
        {kDensity + "[[target]]\nsummary = \"snapshots..x\"\nvalue = 1.0\n", "empty member name"},
        {kDensity + target + "[run]\nstop_after = \"hold\"\n", "no stage 'hold'"},
        {kDensity + target + "[optimizer]\nmethod = \"fast\"\n", "optimizer.method"},
        // toml++ must not see a non-ASCII character outside strings (io/toml_guard.hpp).
        {"[[parameter]]\nkey = \"material.b.density\"\nmin = 1.0\nmax = 2.0\u00e9\n" + target,
         "the character U+00E9 is only allowed inside strings and comments"},
    };
    for (const Case& c : cases) {
        fs::remove_all(out());
        const cmd::Result r = calibrate(c.spec, "--quiet");
        EXPECT_EQ(r.code, 2) << c.spec << r.output;
        EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.expect << "\n" << r.output;
        EXPECT_TRUE(r.output.find("calib.toml:") != std::string::npos ||
                    r.output.find("bad.csv:") != std::string::npos)
            << r.output;  // the file and line
        EXPECT_FALSE(fs::exists(out() / "runs")) << c.spec;
    }
    // A summary path the runs do not write is known after the first run: exit 2 then.
    fs::remove_all(out());
    const cmd::Result r =
        calibrate(kDensity + "[[target]]\nsummary = \"snapshots.fall.density[0]\"\nvalue = 1.0\n", "--quiet");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("has no 'snapshots"), std::string::npos) << r.output;
}

}  // namespace
