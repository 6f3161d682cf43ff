// Checkpoints, --resume, signals and run-time failures through the command line (docs/interface.md §2,
// docs/reliability.md): a run stopped by SIGKILL, SIGINT or SIGTERM and resumed ends with files
// byte-identical to an uninterrupted run; damaged, foreign or missing checkpoints are refused
// (exit 2); a run that blows up exits 1 naming the particle and the time and keeps its last good
// checkpoint.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sinterdem/core/error.hpp"
#include "sinterdem/driver/checkpoint.hpp"
#include "sinterdem/output/run_folder.hpp"
#include "support/case_text.hpp"
#include "support/command.hpp"
#include "support/process.hpp"

namespace {

namespace fs = std::filesystem;

// 27 spheres fall into a die under gravity, then a servo punch presses them while the die heats:
// rebuilds, wall contacts, servo state, thermal expansion, history and track rows. About 22 000
// steps, a fraction of a second on one thread.
constexpr const char* kCase = R"([simulation]
time_step = "auto"
gravity = [0.0, 0.0, -9.81]
[[material]]
name = "m"
density = 7800.0
young_modulus = 2e9
poisson_ratio = 0.3
thermal_expansion = 1e-5
[[interaction]]
materials = ["m", "m"]
friction = 0.3
restitution = 0.5
[particles]
file = "p.csv"
[[wall]]
name = "floor"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "m"
[[wall]]
name = "die"
type = "cylinder"
point = [0.0, 0.0, 0.0]
axis = [0.0, 0.0, 1.0]
radius = 4.5e-3
material = "m"
[[wall]]
name = "punch"
type = "plane"
point = [0.0, 0.0, 8e-3]
normal = [0.0, 0.0, -1.0]
material = "m"
[[stage]]
name = "fall"
duration = 0.02
[[stage]]
name = "press"
duration = 0.02
temperature = [293.0, 393.0]
walls.punch = { pressure = [0.0, 2e5] }
[output]
history_every = 0.001
track = [1, 14]
track_every = 10
)";

class Resume : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() / ("sinterdem_resume_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> jitter(-1e-4, 1e-4), size(0.9e-3, 1.05e-3);
        std::ofstream p(dir_ / "p.csv");
        p << "id,material,x,y,z,radius\n";
        int id = 0;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                for (int k = 0; k < 3; ++k)
                    p << ++id << ",m," << (i - 1) * 2.2e-3 + jitter(rng) << ","
                      << (j - 1) * 2.2e-3 + jitter(rng) << "," << 1.2e-3 + k * 2.2e-3 << "," << size(rng)
                      << "\n";
        write_case("case.toml", kCase);
    }
    void TearDown() override { fs::remove_all(dir_); }

    void write_case(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }

    // `sinterdem run CASE --out OUT --quiet --threads 1 EXTRA`.
    std::vector<std::string> run_args(const fs::path& out, const std::vector<std::string>& extra = {},
                                      const std::string& case_name = "case.toml") const {
        std::vector<std::string> a{
            "run", (dir_ / case_name).string(), "--out", out.string(), "--quiet", "--threads", "1"};
        a.insert(a.end(), extra.begin(), extra.end());
        return a;
    }
    cmd::Result run(const std::vector<std::string>& args) const {
        std::string line;
        for (const auto& a : args) line += "'" + a + "' ";
        return cmd::sinterdem(line);
    }
    // The uninterrupted run every resumed one is compared with.
    fs::path reference() {
        const fs::path out = dir_ / "reference";
        const cmd::Result r = run(run_args(out));
        EXPECT_EQ(r.code, 0) << r.output;
        return out;
    }

    static std::optional<sdem::Checkpoint> checkpoint_of(const fs::path& out) {
        try {
            return sdem::read_checkpoint(out / sdem::kCheckpointPath);
        } catch (const sdem::InputError&) {
            return std::nullopt;  // not written yet
        }
    }

    // Starts a run into OUT, SIGKILLs it as soon as its checkpoint satisfies READY, resumes it.
    // Returns false if the run ended before READY was seen (a machine too busy to catch it).
    bool kill_and_resume(const fs::path& out, const std::function<bool(const sdem::Checkpoint&)>& ready,
                         const std::vector<std::string>& extra = {}) {
        fs::remove_all(out);
        {
            proc::Child child(run_args(out, extra), dir_ / "log.txt");
            const bool seen = proc::wait_until(child, [&] {
                const auto cp = checkpoint_of(out);
                return cp && ready(*cp);
            });
            if (!seen) return false;
            child.signal(SIGKILL);
            EXPECT_EQ(child.wait(), 128 + SIGKILL);
        }
        // The checkpoint cadence is not part of the case's identity: resume with the default.
        const cmd::Result r = run(run_args(out, {"--resume"}));
        EXPECT_EQ(r.code, 0) << r.output;
        return true;
    }

    // history.csv, track.csv, the snapshots and summary.json (but its wall-clock seconds) byte for
    // byte; case.toml only differs by the --set options.
    static void expect_same_results(const fs::path& a, const fs::path& b) {
        for (const char* f : {"history.csv", "track.csv", "snapshots/fall/particles.csv",
                              "snapshots/fall/necks.csv", "snapshots/press/particles.csv",
                              "snapshots/press/necks.csv", "snapshots/press/particles.vtu"}) {
            const std::string ta = cmd::read_text(a / f), tb = cmd::read_text(b / f);
            EXPECT_FALSE(ta.empty()) << f;
            EXPECT_TRUE(ta == tb) << f << " differs (" << ta.size() << " vs " << tb.size() << " bytes)";
        }
        auto summary = [](const fs::path& dir) {
            nlohmann::json j = nlohmann::json::parse(cmd::read_text(dir / "summary.json"));
            j.erase("wall_seconds");
            return j.dump(1);
        };
        EXPECT_EQ(summary(a), summary(b));
    }

    fs::path dir_;
};

TEST_F(Resume, FromTheStageEndCheckpointGivesIdenticalResults) {
    const fs::path ref = reference();
    const fs::path out = dir_ / "killed";
    // No timed checkpoints: the one at the end of "fall" is current while "press" runs.
    bool done = false;
    for (int attempt = 0; attempt < 3 && !done; ++attempt)
        done = kill_and_resume(
            out, [](const sdem::Checkpoint& cp) { return cp.runner.stage == 0 && cp.runner.stage_finished; });
    ASSERT_TRUE(done) << "the run always finished before its stage-end checkpoint was seen";
    expect_same_results(ref, out);
    EXPECT_EQ(nlohmann::json::parse(cmd::read_text(out / "summary.json"))["status"], "completed");
}

TEST_F(Resume, AfterSigkillInTheMiddleOfAStageGivesIdenticalResults) {
    const fs::path ref = reference();
    const fs::path out = dir_ / "killed";
    // Timed checkpoints every 10 ms of wall time; kill after one inside the first stage.
    bool done = false;
    for (int attempt = 0; attempt < 3 && !done; ++attempt)
        done = kill_and_resume(
            out, [](const sdem::Checkpoint& cp) { return cp.steps > 0 && !cp.runner.stage_finished; },
            {"--set", "output.checkpoint_every=0.01"});
    ASSERT_TRUE(done) << "the run always finished before a timed checkpoint was seen";
    expect_same_results(ref, out);
}

// Starts a run into OUT, sends SIG once its first checkpoint is there, checks what an interrupted
// run leaves (exit 130 / 143, checkpoint, summary of the same state), resumes it and compares with REF.
void expect_interrupt_and_resume(int sig, const fs::path& ref, const fs::path& out,
                                 const std::vector<std::string>& args, const fs::path& log,
                                 const std::vector<std::string>& snapshot_files) {
    {
        proc::Child child(args, log);
        // The first checkpoint is written before the first step, once the handlers are in place.
        ASSERT_TRUE(proc::wait_until(child, [&] { return fs::exists(out / sdem::kCheckpointPath); }));
        child.signal(sig);
        EXPECT_EQ(child.wait(), sig == SIGINT ? 130 : 143) << cmd::read_text(log);
    }
    const sdem::Checkpoint cp = sdem::read_checkpoint(out / sdem::kCheckpointPath);
    const nlohmann::json summary = nlohmann::json::parse(cmd::read_text(out / "summary.json"));
    EXPECT_EQ(summary["status"], "interrupted");
    EXPECT_EQ(summary["interrupted_by"], sig == SIGINT ? "SIGINT" : "SIGTERM");
    EXPECT_EQ(summary["steps"], cp.steps);  // the outputs and the checkpoint are of one state
    const auto history = cmd::read_csv(out / "history.csv");
    ASSERT_FALSE(history.empty());
    EXPECT_LE(std::stod(history.back().at("time")), cp.time);
    std::vector<std::string> resume = args;
    resume.push_back("--resume");
    std::string line;
    for (const auto& a : resume) line += "'" + a + "' ";
    const cmd::Result r = cmd::sinterdem(line);
    ASSERT_EQ(r.code, 0) << r.output;
    for (const std::string& f : snapshot_files)
        EXPECT_TRUE(cmd::read_text(ref / f) == cmd::read_text(out / f)) << f << " differs";
}

TEST_F(Resume, SigintWritesACheckpointAndTheOutputsAndExits130) {
    const fs::path ref = reference(), out = dir_ / "sigint";
    expect_interrupt_and_resume(SIGINT, ref, out, run_args(out), dir_ / "log.txt", {});
    expect_same_results(ref, out);
}

TEST_F(Resume, SigtermWritesACheckpointAndTheOutputsAndExits143) {
    const fs::path ref = reference(), out = dir_ / "sigterm";
    expect_interrupt_and_resume(SIGTERM, ref, out, run_args(out), dir_ / "log.txt", {});
    expect_same_results(ref, out);
}

TEST_F(Resume, GeneratedSpecimenRunResumesWithoutGeneratingAgain) {
    // 80 NiAl grains generated in a die, pressed at a prescribed punch speed and held (a pressure
    // servo would end these 20-us stages off its target, which the stage-end check refuses).
    write_case("gen.toml", "[simulation]\ntime_step = \"auto\"\nmass_scaling = 1e6\n\n" + casetext::niAl() +
                               casetext::rigid_steel() + casetext::interaction("NiAl", "NiAl") +
                               casetext::interaction("NiAl", "steel", "0.1") + R"([particles.generate]
container = "die"
count = 80
relative_density = 0.55
[[particles.generate.phase]]
material = "NiAl"
size = { distribution = "lognormal", median_diameter = 10e-6, sigma_ln = 0.2, min_diameter = 7e-6, max_diameter = 14e-6 }

)" + casetext::floor_plane() + casetext::plane("punch", "[0.0, 0.0, 1.0]", "[0.0, 0.0, -1.0]") +
                               casetext::cylinder("die", "[0.0, 0.0, 0.0]", "[0.0, 0.0, 1.0]", "1.8e-5") +
                               R"([[stage]]
name = "press"
duration = 2e-5
walls.punch = { velocity = [0.0, 0.0, -0.05] }
[[stage]]
name = "hold"
duration = 1e-5
)");
    const fs::path ref = dir_ / "gen_reference", out = dir_ / "gen";
    const cmd::Result r = run(run_args(ref, {}, "gen.toml"));
    ASSERT_EQ(r.code, 0) << r.output;
    expect_interrupt_and_resume(SIGINT, ref, out, run_args(out, {}, "gen.toml"), dir_ / "log.txt",
                                {"history.csv", "specimen.csv", "snapshots/press/particles.csv",
                                 "snapshots/hold/particles.csv", "snapshots/hold/necks.csv"});
    auto summary = [](const fs::path& dir) {
        nlohmann::json j = nlohmann::json::parse(cmd::read_text(dir / "summary.json"));
        j.erase("wall_seconds");
        for (const char* timing : {"seconds", "insertion_seconds"}) j["specimen"]["generation"].erase(timing);
        return j;
    };
    EXPECT_TRUE(summary(out).contains("specimen"));
    EXPECT_EQ(summary(ref).dump(1), summary(out).dump(1));
}

TEST_F(Resume, WritesADeletedSnapshotOfAFinishedStageAgainFromThatStageEnd) {
    const fs::path ref = reference();
    // A finished run whose first stage's snapshot is deleted before --resume.
    const fs::path out = dir_ / "lost";
    fs::copy(ref, out, fs::copy_options::recursive);
    fs::remove_all(out / "snapshots/fall");
    const cmd::Result r = run(run_args(out, {"--resume"}));
    EXPECT_EQ(r.code, 0) << r.output;
    expect_same_results(ref, out);
    EXPECT_TRUE(cmd::read_text(out / "snapshots/fall/particles.vtu") ==
                cmd::read_text(ref / "snapshots/fall/particles.vtu"));
    EXPECT_TRUE(cmd::read_text(out / "snapshots/fall/necks.vtu") ==
                cmd::read_text(ref / "snapshots/fall/necks.vtu"));
}

TEST_F(Resume, RefusesDamagedForeignAndMissingCheckpoints) {
    const fs::path ref = reference();
    // A finished run resumes to itself.
    EXPECT_EQ(run(run_args(ref, {"--resume"})).code, 0);

    const fs::path bad = dir_ / "bad";
    fs::copy(ref, bad, fs::copy_options::recursive);
    const fs::path ck = bad / sdem::kCheckpointPath;
    {
        std::fstream f(ck, std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(static_cast<std::streamoff>(fs::file_size(ck) / 2));
        f.put('\x5a');
    }
    cmd::Result r = run(run_args(bad, {"--resume"}));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.output.find("checkpoint.bin: it is corrupt"), std::string::npos) << r.output;

    fs::resize_file(ck, 30);
    r = run(run_args(bad, {"--resume"}));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.output.find("checkpoint.bin"), std::string::npos) << r.output;

    // Another case: a changed value, or changed particles.
    r = run(run_args(ref, {"--resume", "--set", "stage.press.duration=0.03"}));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.output.find("written for another case"), std::string::npos) << r.output;
    // Threads and checkpoint cadence do not change the results, so they may differ.
    EXPECT_EQ(run(run_args(ref, {"--resume", "--set", "output.checkpoint_every=5"})).code, 0);

    // A log shorter than the checkpoint recorded cannot be continued.
    const fs::path short_log = dir_ / "short";
    fs::copy(ref, short_log, fs::copy_options::recursive);
    fs::resize_file(short_log / "history.csv", 10);
    r = run(run_args(short_log, {"--resume"}));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.output.find("history.csv"), std::string::npos) << r.output;

    r = run(run_args(dir_ / "nothing", {"--resume"}));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.output.find("no checkpoint"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "nothing"));
    EXPECT_EQ(run(run_args(ref, {"--resume", "--force"})).code, 2);
}

TEST_F(Resume, BlowUpExitsOneNamingParticleAndTimeAndKeepsTheLastGoodCheckpoint) {
    // A fixed step and a punch driven into the packing at 5 m/s: the contacts stiffen past the
    // step's stability limit early in "press".
    std::string text = kCase;
    text.replace(text.find("time_step = \"auto\""), 18, "time_step = 2e-6");
    text.replace(text.find("walls.punch = { pressure = [0.0, 2e5] }"), 39,
                 "walls.punch = { velocity = [0.0, 0.0, -5.0] }");
    write_case("blow.toml", text);
    const fs::path out = dir_ / "blow";
    const cmd::Result r = run(run_args(out, {}, "blow.toml"));
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find("particle "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(" at t = 0.02"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("checkpoint of the last good state (t = 0.02 s"), std::string::npos) << r.output;
    const auto cp = checkpoint_of(out);
    ASSERT_TRUE(cp.has_value());
    EXPECT_EQ(cp->runner.stage, 0u);  // the end of "fall", before anything went wrong
    EXPECT_TRUE(cp->runner.stage_finished);
    EXPECT_EQ(cp->time, 0.02);
    const nlohmann::json summary = nlohmann::json::parse(cmd::read_text(out / "summary.json"));
    EXPECT_EQ(summary["status"], "failed");
    EXPECT_TRUE(summary["snapshots"].contains("fall"));
    // The kept checkpoint is a valid one: resuming it replays the same failure.
    const std::string first = r.output.substr(0, r.output.find("; the checkpoint"));
    const cmd::Result again = run(run_args(out, {"--resume"}, "blow.toml"));
    EXPECT_EQ(again.code, 1);
    EXPECT_NE(again.output.find(first.substr(first.find("the simulation failed"))), std::string::npos)
        << again.output;
}

TEST_F(Resume, EveryFileOfARunIsInTheManifestAndNoTemporaryIsLeft) {
    const fs::path ref = reference();
    const nlohmann::json manifest =
        nlohmann::json::parse(cmd::read_text(ref / sdem::RunFolder::kManifestName));
    std::vector<std::string> listed = manifest["files"];
    for (const auto& e : fs::recursive_directory_iterator(ref)) {
        if (!e.is_regular_file()) continue;
        const std::string rel = fs::relative(e.path(), ref).generic_string();
        EXPECT_EQ(rel.find(".tmp."), std::string::npos) << rel;
        if (rel == sdem::RunFolder::kManifestName) continue;
        EXPECT_NE(std::find(listed.begin(), listed.end(), rel), listed.end())
            << rel << " is not in the manifest";
    }
    EXPECT_NE(std::find(listed.begin(), listed.end(), sdem::kCheckpointPath), listed.end());
}

}  // namespace

namespace {

// A bonded simple cubic lattice of 27 NiAl spheres in a periodic box (tests/physics/test_cracks.cpp):
// sintered at 1400 °C, then cooled so that its bonds, in uniform tension, break.
constexpr const char* kCrackCase = R"([simulation]
time_step = 0.05
mass_scaling = "auto"
[domain]
min = [0.0, 0.0, 0.0]
max = [2.9925e-5, 2.9925e-5, 2.9925e-5]
periodic = [true, true, true]
[[material]]
name = "NiAl"
density = 5910.0
young_modulus = 183e9
poisson_ratio = 0.34
thermal_expansion = 11.5e-6
reference_temperature = 1673.0
tensile_strength = 0.5e6
[[interaction]]
materials = ["NiAl", "NiAl"]
friction = 0.3
damping_ratio = 0.3
[interaction.sintering]
onset_temperature = 1273.0
atomic_volume = 1.20e-29
diffusion_prefactor = 2.55e-5
activation_enthalpy = 185e3
grain_boundary_width = 0.5e-9
dihedral_angle = 147.0
driving_force = false
[interaction.bond]
tensile_strength = 50e6
[particles]
file = "lattice.csv"
[[stage]]
name = "sinter"
duration = 100.0
temperature = 1673.0
[[stage]]
name = "cool"
duration = 100.0
temperature = [1673.0, 1200.0]
[output]
history_every = 1.0
)";

}  // namespace

TEST_F(Resume, CracksOfAResumedRunAreThoseOfAnUninterruptedOne) {
    {
        std::ofstream p(dir_ / "lattice.csv");
        p << "id,material,x,y,z,radius\n";
        const double d = 2.9925e-5 / 3.0;
        int id = 0;
        for (int iz = 0; iz < 3; ++iz)
            for (int iy = 0; iy < 3; ++iy)
                for (int ix = 0; ix < 3; ++ix)
                    p << ++id << ",NiAl," << (ix + 0.5) * d << "," << (iy + 0.5) * d << "," << (iz + 0.5) * d
                      << ",5e-6\n";
    }
    write_case("case.toml", kCrackCase);
    const fs::path ref = dir_ / "reference", two = dir_ / "two", out = dir_ / "killed";
    ASSERT_EQ(run(run_args(ref)).code, 0);
    std::vector<std::string> args = run_args(two);
    args.back() = "2";  // --threads 2
    ASSERT_EQ(run(args).code, 0);
    bool done = false;
    for (int attempt = 0; attempt < 3 && !done; ++attempt)
        done = kill_and_resume(
            out, [](const sdem::Checkpoint& cp) { return cp.runner.stage == 0 && cp.runner.stage_finished; });
    ASSERT_TRUE(done) << "the run always finished before its stage-end checkpoint was seen";
    const std::string cracks = cmd::read_text(ref / "cracks.csv");
    EXPECT_GT(std::count(cracks.begin(), cracks.end(), '\n'), 81) << "the bonds and some particles fail";
    for (const fs::path& other : {two, out}) {
        for (const char* f : {"cracks.csv", "history.csv", "snapshots/cool/broken_bonds.vtu"})
            EXPECT_TRUE(cmd::read_text(ref / f) == cmd::read_text(other / f)) << f << " of " << other;
        const auto counts = [](const fs::path& dir) {
            return nlohmann::json::parse(cmd::read_text(dir / "summary.json"))["cracks"].dump();
        };
        EXPECT_EQ(counts(ref), counts(other));
    }
    const nlohmann::json c = nlohmann::json::parse(cmd::read_text(ref / "summary.json"))["cracks"];
    EXPECT_EQ(c["cool"]["neck"]["NiAl-NiAl"], 81);
    EXPECT_EQ(c["sinter"]["neck"]["NiAl-NiAl"], 0);
}
