// The output folder and the user's files (docs/reliability.md, "Output folder safety"): one
// process at a time per folder, the run's own inputs and the user's files never replaced or
// deleted, stage names that cannot leave the folder, material names that survive the particle
// files, and environment failures (unwritable folder, file-size limit, damaged checkpoint)
// reported as such.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sinterdem/core/error.hpp"
#include "sinterdem/driver/checkpoint.hpp"
#include "sinterdem/io/particle_file.hpp"
#include "sinterdem/output/csv.hpp"
#include "sinterdem/output/run_folder.hpp"
#include "support/case_text.hpp"
#include "support/command.hpp"
#include "support/process.hpp"
#include "support/test_dir.hpp"

namespace {

namespace fs = std::filesystem;

class FolderSafety : public ::testing::Test {
  protected:
    void write(const fs::path& p, const std::string& text) {
        fs::create_directories(p.parent_path());
        std::ofstream(p, std::ios::binary) << text;
    }
    static std::string read(const fs::path& p) { return cmd::read_text(p); }
    // P quoted for the shell (built piecewise: GCC 12 warns, -Wrestrict, on "'" + s + "'").
    static std::string q(const fs::path& p) {
        std::string out(1, '\'');
        out += p.string();
        out += '\'';
        return out;
    }

    // Two particles on a floor, 1 µs steps; STAGES replaces the single short stage.
    fs::path small_case(const fs::path& file,
                        const std::string& stages = "[[stage]]\nname = \"settle\"\nduration = 1e-5\n",
                        const std::string& material = "m") {
        std::string head = cmd::floor_case_head();
        if (material != "m") {
            for (std::size_t at; (at = head.find("\"m\"")) != std::string::npos;)
                head.replace(at, 3, casetext::quoted(material));
        }
        write(file.parent_path() / "p.csv", "id,material,x,y,z,radius\n1," + material + ",0,0,1e-3,1e-3\n2," +
                                                material + ",3e-3,0,1e-3,1e-3\n");
        write(file, head + stages);
        return file;
    }

    // 30 NiAl grains generated in a die and pressed for a few steps (at a prescribed punch speed: a
    // pressure-held punch would not reach its target in so short a stage, which the run refuses).
    fs::path generated_case(const fs::path& file) {
        write(file, "[simulation]\ntime_step = \"auto\"\nmass_scaling = 1e6\n\n" + casetext::niAl() +
                        casetext::rigid_steel() + casetext::interaction("NiAl", "NiAl") +
                        casetext::interaction("NiAl", "steel", "0.1") +
                        R"([particles.generate]
container = "die"
count = 30
relative_density = 0.5
[[particles.generate.phase]]
material = "NiAl"
size = { distribution = "lognormal", median_diameter = 10e-6, sigma_ln = 0.2, min_diameter = 7e-6, max_diameter = 14e-6 }

)" + casetext::floor_plane() +
                        casetext::plane("punch", "[0.0, 0.0, 1.0]", "[0.0, 0.0, -1.0]") +
                        casetext::cylinder("die", "[0.0, 0.0, 0.0]", "[0.0, 0.0, 1.0]", "1.5e-5") +
                        R"([[stage]]
name = "press"
duration = 2e-6
walls.punch = { velocity = [0.0, 0.0, -0.05] }
)");
        return file;
    }

    support::TestDir tmp_{"sinterdem_folder"};
};

// --- D4: one run per folder -------------------------------------------------------------------

TEST_F(FolderSafety, TwoRunsStartedAtOnceIntoOneFolderLetExactlyOneProceed) {
    // Long enough (50 000 steps) that the two runs overlap; each trial starts both at once.
    const fs::path c =
        small_case(tmp_ / "case.toml",
                   "[[stage]]\nname = \"settle\"\nduration = 5e-2\n[output]\nhistory_every = 1e-4\n");
    for (int trial = 0; trial < 4; ++trial) {
        const fs::path out = tmp_ / ("out" + std::to_string(trial));
        const fs::path log_a = tmp_ / ("a" + std::to_string(trial)),
                       log_b = tmp_ / ("b" + std::to_string(trial));
        int a = 0, b = 0;
        {
            proc::Child first({"run", c.string(), "--out", out.string(), "--quiet"}, log_a);
            proc::Child second(
                {"run", c.string(), "--out", out.string(), "--quiet", "--set", "interaction.0.friction=0.5"},
                log_b);
            a = first.wait();
            b = second.wait();
        }
        ASSERT_TRUE((a == 0 && b == 2) || (a == 2 && b == 0))
            << "trial " << trial << ": exits " << a << " and " << b << "\n"
            << read(log_a) << read(log_b);
        const std::string refused = read(a == 2 ? log_a : log_b);
        EXPECT_NE(refused.find(out.string()), std::string::npos) << refused;
        // The history is one run's: every row has the header's number of fields.
        const std::string h = read(out / "history.csv");
        const auto commas = [](const std::string& line) { return std::count(line.begin(), line.end(), ','); };
        std::istringstream in(h);
        std::string header, line;
        std::getline(in, header);
        while (std::getline(in, line)) ASSERT_EQ(commas(line), commas(header)) << line;
    }
}

// D15: a report while a run writes into the folder would race it on the manifest.
TEST_F(FolderSafety, ReportAndRunsAreRefusedWhileAnotherProcessHoldsTheFolder) {
    const fs::path c = small_case(tmp_ / "case.toml");
    const fs::path out = tmp_ / "out";
    ASSERT_EQ(cmd::sinterdem("run " + q(c) + " --out " + q(out) + " --quiet").code, 0);
    const std::string manifest = read(out / sdem::RunFolder::kManifestName);
    {
        std::optional<sdem::FolderLock> held = sdem::FolderLock::try_lock(out);  // as a live run holds it
        ASSERT_TRUE(held.has_value());
        cmd::Result r = cmd::sinterdem("report " + q(out));
        EXPECT_EQ(r.code, 2) << r.output;
        EXPECT_NE(r.output.find(out.string() + " is in use"), std::string::npos) << r.output;
        EXPECT_FALSE(fs::exists(out / "report.md"));
        r = cmd::sinterdem("run " + q(c) + " --out " + q(out) + " --quiet --force");
        EXPECT_EQ(r.code, 2) << r.output;
        EXPECT_NE(r.output.find(out.string() + " is in use"), std::string::npos) << r.output;
        EXPECT_EQ(read(out / sdem::RunFolder::kManifestName), manifest);
    }
    // The lock ends with its holder.
    EXPECT_EQ(cmd::sinterdem("run " + q(c) + " --out " + q(out) + " --quiet --force").code, 0);
}

// --- D5: --force never touches the run's own inputs --------------------------------------------

TEST_F(FolderSafety, ForceRefusesToDeleteTheGeneratedSpecimenItRunsFrom) {
    const fs::path g = generated_case(tmp_ / "gen.toml");
    const fs::path d = tmp_ / "g";
    cmd::Result r = cmd::sinterdem("generate " + q(g) + " --out " + q(d) + " --quiet");
    ASSERT_EQ(r.code, 0) << r.output;
    const std::string specimen = read(d / "specimen.csv"), resolved = read(d / "case.toml");
    r = cmd::sinterdem("run " + q(d / "case.toml") + " --out " + q(d) + " --quiet --force");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find((d / "case.toml").string()), std::string::npos) << r.output;
    EXPECT_EQ(read(d / "specimen.csv"), specimen);
    EXPECT_EQ(read(d / "case.toml"), resolved);
    EXPECT_EQ(cmd::sinterdem("check " + q(d / "case.toml")).code, 0);
    // Another case whose particle file is the generated specimen: the file is protected too.
    const fs::path other = tmp_ / "other.toml";
    std::string text = resolved;
    write(other, text);
    r = cmd::sinterdem("run " + q(other) + " --out " + q(d) + " --quiet --force");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("the particle file"), std::string::npos) << r.output;
    EXPECT_EQ(read(d / "specimen.csv"), specimen);
}

TEST_F(FolderSafety, AUserCaseFileInTheOutputFolderIsNeverReplaced) {
    const fs::path d = tmp_ / "s";
    const fs::path c = small_case(d / "case.toml");
    write(c, "# my own notes\n" + read(c));
    const std::string mine = read(c);
    for (const char* force : {"", " --force"}) {
        const cmd::Result r = cmd::sinterdem("run " + q(c) + " --out " + q(d) + " --quiet" + force);
        EXPECT_EQ(r.code, 2) << r.output;
        EXPECT_NE(r.output.find("the case file " + c.string()), std::string::npos) << r.output;
        EXPECT_EQ(read(c), mine);
    }
    // The advice works: a subfolder as the output.
    EXPECT_EQ(cmd::sinterdem("run " + q(c) + " --out " + q(d / "run") + " --quiet").code, 0);
    EXPECT_EQ(read(c), mine);
}

// --- D6: the user's files without --force; report's own files ---------------------------------

TEST_F(FolderSafety, AGeneratedRunDoesNotReplaceTheUsersSpecimenFiles) {
    const fs::path g = generated_case(tmp_ / "gen.toml");
    for (const char* name : {"specimen.csv", "specimen.vtu"}) {
        const fs::path d = tmp_ / (std::string("u_") + name);
        write(d / name, "mine");
        const cmd::Result r = cmd::sinterdem("run " + q(g) + " --out " + q(d) + " --quiet");
        EXPECT_EQ(r.code, 2) << r.output;
        EXPECT_NE(r.output.find("holds the results of another run"), std::string::npos) << r.output;
        EXPECT_EQ(read(d / name), "mine");
    }
}

TEST_F(FolderSafety, ReportKeepsAReportMdItDidNotWrite) {
    const fs::path c = small_case(tmp_ / "case.toml");
    const fs::path out = tmp_ / "out";
    ASSERT_EQ(cmd::sinterdem("run " + q(c) + " --out " + q(out) + " --quiet").code, 0);
    write(out / "report.md", "my own report");
    const std::string manifest = read(out / sdem::RunFolder::kManifestName);
    const cmd::Result r = cmd::sinterdem("report " + q(out));
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find((out / "report.md").string()), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("Traceback"), std::string::npos) << r.output;
    EXPECT_EQ(read(out / "report.md"), "my own report");
    EXPECT_EQ(read(out / sdem::RunFolder::kManifestName), manifest);
}

TEST_F(FolderSafety, ReportKeepsSameNamedPlotsItDidNotWriteAndListsOnlyItsOwn) {
    if (!cmd::system_python_has_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
    const fs::path c = small_case(tmp_ / "case.toml");
    const fs::path out = tmp_ / "out";
    ASSERT_EQ(cmd::sinterdem("run " + q(c) + " --out " + q(out) + " --quiet").code, 0);
    write(out / "plots/density_temperature.png", "my own figure");
    cmd::Result r = cmd::sinterdem("report " + q(out));
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(read(out / "plots/density_temperature.png"), "my own figure");
    EXPECT_NE(r.output.find("density_temperature.png exists and sinterdem did not write it"),
              std::string::npos)
        << r.output;
    const std::vector<std::string> listed =
        nlohmann::json::parse(read(out / sdem::RunFolder::kManifestName))["files"];
    EXPECT_EQ(std::count(listed.begin(), listed.end(), "plots/density_temperature.png"), 0);
    EXPECT_EQ(std::count(listed.begin(), listed.end(), "report.md"), 1);
    for (const auto& f : listed) EXPECT_TRUE(fs::exists(out / f)) << f;
    // A report rewrites its own report.md and plots; --force then removes them, never the user's.
    EXPECT_EQ(cmd::sinterdem("report " + q(out)).code, 0);
    ASSERT_EQ(cmd::sinterdem("run " + q(c) + " --out " + q(out) + " --quiet --force").code, 0);
    EXPECT_FALSE(fs::exists(out / "report.md"));
    EXPECT_EQ(read(out / "plots/density_temperature.png"), "my own figure");
}

// D13: damaged bytes in the files the report reads.
TEST_F(FolderSafety, ReportReadsNonUtf8BytesGracefully) {
    if (!cmd::system_python_has_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
    const fs::path c = small_case(tmp_ / "case.toml");
    const fs::path out = tmp_ / "out";
    ASSERT_EQ(cmd::sinterdem("run " + q(c) + " --out " + q(out) + " --quiet").code, 0);
    for (const char* f : {"history.csv", "snapshots/settle/particles.csv"}) {
        std::ofstream(out / f, std::ios::app | std::ios::binary) << "\xe9t\xe9,\xff\xfe\n";
    }
    const cmd::Result r = cmd::sinterdem("report " + q(out));
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(r.output.find("Traceback"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("history.csv is not valid UTF-8"), std::string::npos) << r.output;
    EXPECT_TRUE(fs::exists(out / "report.md"));
}

// --- D7: stage names ----------------------------------------------------------------------------

TEST_F(FolderSafety, StageNamesThatAreNotOneSafeFolderNameAreRejectedAtInput) {
    const fs::path c = small_case(tmp_ / "case.toml");
    const std::string text = read(c);
    for (const std::string& name :
         std::vector<std::string>{"x/../settle", "../../escape", ".", "..", "a\\\\b", "a\\nb", "tab\\there",
                                  std::string(256, 'n')}) {
        std::string t = text;
        t.replace(t.find("name = \"settle\""), 15, "name = \"" + name + "\"");
        const fs::path bad = tmp_ / "bad.toml";
        write(bad, t);
        const cmd::Result r = cmd::sinterdem("run " + q(bad) + " --out " + q(tmp_ / "out") + " --quiet");
        EXPECT_EQ(r.code, 2) << name << ": " << r.output;
        EXPECT_NE(r.output.find("bad.toml:"), std::string::npos) << r.output;
        EXPECT_NE(r.output.find("stage[0].name"), std::string::npos) << r.output;
        EXPECT_FALSE(fs::exists(tmp_ / "out")) << name;
        EXPECT_FALSE(fs::exists(tmp_.path().parent_path() / "escape"));
    }
    // Through --set as well, naming the option.
    const cmd::Result r = cmd::sinterdem("check " + q(c) + " --set 'stage.0.name=\"../x\"'");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("--set"), std::string::npos) << r.output;
    // Unicode, commas, quotes and blanks stay allowed: they are quoted in the CSV files.
    std::string t = text;
    t.replace(t.find("name = \"settle\""), 15, "name = \"Sinter, \\\"heiß\\\" \"");
    write(tmp_ / "ok.toml", t);
    const cmd::Result ok =
        cmd::sinterdem("run " + q(tmp_ / "ok.toml") + " --out " + q(tmp_ / "ok") + " --quiet");
    EXPECT_EQ(ok.code, 0) << ok.output;
    EXPECT_TRUE(fs::exists(tmp_ / "ok/snapshots/Sinter, \"heiß\" /particles.csv"));
}

// --- D9: material names in the particle files ---------------------------------------------------

TEST_F(FolderSafety, MaterialNamesWithCommasAndQuotesRoundTripThroughTheParticleFile) {
    std::string csv = "id,material,x,y,z,radius\n";
    const std::vector<std::string> names{"Ni,Al", "say \"hi\"", "plain", ",", "\""};
    for (std::size_t k = 0; k < names.size(); ++k) {
        sdem::csv_append(csv, static_cast<int>(k + 1));
        sdem::csv_append(csv, std::string_view(names[k]));
        for (double v : {0.0, 0.0, 1e-3 * double(k + 1), 1e-4}) sdem::csv_append(csv, v);
        csv += '\n';
    }
    const auto records = sdem::parse_particle_file(csv, "p.csv");
    ASSERT_EQ(records.size(), names.size());
    for (std::size_t k = 0; k < names.size(); ++k) EXPECT_EQ(records[k].material, names[k]);
    // Blanks around a quoted field go, inside it they stay; a broken quote is named.
    EXPECT_EQ(
        sdem::parse_particle_file("id,material,x,y,z,radius\n1 , \" a b \" ,0,0,0,1\n", "p.csv")[0].material,
        " a b ");
    for (const char* bad : {"1,\"Ni,0,0,0,1\n", "1,\"Ni\"x,0,0,0,1\n"}) {
        try {
            sdem::parse_particle_file(std::string("id,material,x,y,z,radius\n") + bad, "p.csv");
            FAIL() << bad;
        } catch (const sdem::InputError& e) {
            EXPECT_NE(std::string(e.what()).find("p.csv:2:"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("quoted field"), std::string::npos) << e.what();
        }
    }
}

TEST_F(FolderSafety, AGeneratedSpecimenWithACommaInAMaterialNameIsReadBack) {
    // The specimen.csv of a generated run is the particle file of its resolved case.
    const fs::path g = generated_case(tmp_ / "gen.toml");
    std::string text = read(g);
    for (std::size_t at = 0; (at = text.find("\"NiAl\"", at)) != std::string::npos; at += 7)
        text.replace(at, 6, "\"Ni,Al\"");
    write(g, text);
    const fs::path out = tmp_ / "out";
    cmd::Result r = cmd::sinterdem("run " + q(g) + " --out " + q(out) + " --quiet");
    ASSERT_EQ(r.code, 0) << r.output;
    const auto specimen = sdem::read_particle_file((out / "specimen.csv").string());
    ASSERT_FALSE(specimen.empty());
    EXPECT_EQ(specimen[0].material, "Ni,Al");
    EXPECT_EQ(cmd::sinterdem("check " + q(out / "case.toml")).code, 0);
    // --resume rebuilds the simulation from specimen.csv (a finished run resumes to itself).
    r = cmd::sinterdem("run " + q(g) + " --out " + q(out) + " --quiet --resume");
    EXPECT_EQ(r.code, 0) << r.output;
    // Names the particle files could not hold are refused at input.
    for (const char* name : {"Ni\\nAl", " NiAl", "NiAl\\t"}) {
        std::string t = text;
        for (std::size_t at = 0; (at = t.find("\"Ni,Al\"", at)) != std::string::npos; at += 2)
            t.replace(at, 7, std::string("\"") + name + "\"");
        write(tmp_ / "bad.toml", t);
        r = cmd::sinterdem("check " + q(tmp_ / "bad.toml"));
        EXPECT_EQ(r.code, 2) << r.output;
        EXPECT_NE(r.output.find("material[0].name"), std::string::npos) << r.output;
    }
}

// --- D11: an empty claim, and advice that does not go round in circles -------------------------

TEST_F(FolderSafety, AnEmptyClaimIsNoResultAndTheResumeAdviceLeadsSomewhere) {
    const fs::path c = small_case(tmp_ / "case.toml");
    // What a start refused after the claim (or killed during generation) leaves.
    const fs::path empty = tmp_ / "empty";
    write(empty / sdem::RunFolder::kManifestName, R"({"program": "sinterdem", "version": "0", "files": []})");
    cmd::Result r = cmd::sinterdem("run " + q(c) + " --out " + q(empty) + " --quiet");
    EXPECT_EQ(r.code, 0) << r.output;

    // A run killed before its first checkpoint: its files are there, the checkpoint is not.
    const fs::path out = tmp_ / "out";
    ASSERT_EQ(cmd::sinterdem("run " + q(c) + " --out " + q(out) + " --quiet").code, 0);
    fs::remove_all(out / "checkpoint");
    r = cmd::sinterdem("run " + q(c) + " --out " + q(out) + " --quiet --resume");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;
    r = cmd::sinterdem("run " + q(c) + " --out " + q(out) + " --quiet --force");
    EXPECT_EQ(r.code, 0) << r.output;
}

// --- D12: environment failures ------------------------------------------------------------------

TEST_F(FolderSafety, AnUnwritableOutputFolderIsBadInputNamingIt) {
    const cmd::Result r =
        cmd::sinterdem("run " + q(small_case(tmp_ / "case.toml")) + " --out /proc/self --quiet");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("cannot write into the output folder /proc/self"), std::string::npos) << r.output;
}

TEST_F(FolderSafety, ACheckpointThatIsAFolderIsBadInputNamingIt) {
    const fs::path c = small_case(tmp_ / "case.toml");
    const fs::path out = tmp_ / "out";
    ASSERT_EQ(cmd::sinterdem("run " + q(c) + " --out " + q(out) + " --quiet").code, 0);
    fs::remove(out / sdem::kCheckpointPath);
    fs::create_directories(out / sdem::kCheckpointPath);
    const cmd::Result r = cmd::sinterdem("run " + q(c) + " --out " + q(out) + " --quiet --resume");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find((out / sdem::kCheckpointPath).string() + " is not a regular file"),
              std::string::npos)
        << r.output;
}

TEST_F(FolderSafety, AFileSizeLimitFailsLikeAFullDiskAndLeavesNoTemporary) {
    // history.csv outgrows 64 KiB after the first checkpoints.
    const fs::path c =
        small_case(tmp_ / "case.toml",
                   "[[stage]]\nname = \"settle\"\nduration = 2e-2\n[output]\nhistory_every = 1e-6\n");
    const fs::path out = tmp_ / "out";
    const cmd::Result r = cmd::sinterdem("run " + q(c) + " --out " + q(out) + " --quiet", "ulimit -f 128;");
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find("File too large"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("the checkpoint of the last good state"), std::string::npos) << r.output;
    for (const auto& e : fs::recursive_directory_iterator(out))
        EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
    EXPECT_TRUE(fs::exists(out / sdem::kCheckpointPath));
}

// --- D16: files of finished stages deleted before --resume --------------------------------------

TEST_F(FolderSafety, ResumeRestoresADeletedCaseTomlAndSnapshot) {
    const fs::path c =
        small_case(tmp_ / "case.toml",
                   "[[stage]]\nname = \"a\"\nduration = 1e-5\n[[stage]]\nname = \"b\"\nduration = 1e-5\n");
    const fs::path out = tmp_ / "out";
    ASSERT_EQ(cmd::sinterdem("run " + q(c) + " --out " + q(out) + " --quiet").code, 0);
    const std::string resolved = read(out / "case.toml");
    std::vector<std::string> snapshot;
    const std::vector<std::string> files{"particles.csv", "particles.vtu", "necks.csv", "necks.vtu"};
    for (const auto& f : files) snapshot.push_back(read(out / "snapshots/a" / f));
    auto summary = [&] {
        nlohmann::json j = nlohmann::json::parse(read(out / "summary.json"));
        j.erase("wall_seconds");
        return j.dump(1);
    };
    const std::string finished = summary();

    // The run is finished; both are lost: the resume writes them again, byte for byte.
    fs::remove(out / "case.toml");
    fs::remove_all(out / "snapshots/a");
    cmd::Result r = cmd::sinterdem("run " + q(c) + " --out " + q(out) + " --quiet --resume");
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(read(out / "case.toml"), resolved);
    for (std::size_t k = 0; k < files.size(); ++k)
        EXPECT_TRUE(read(out / "snapshots/a" / files[k]) == snapshot[k]) << files[k];
    EXPECT_EQ(summary(), finished);

    // Without the checkpoint of that stage end the snapshot is named as lost.
    fs::remove(out / "snapshots/a/necks.csv");
    fs::remove(out / "checkpoint/stage-0.bin");
    r = cmd::sinterdem("run " + q(c) + " --out " + q(out) + " --quiet --resume");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find((out / "snapshots/a/necks.csv").string()), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("'a'"), std::string::npos) << r.output;
}

}  // namespace
