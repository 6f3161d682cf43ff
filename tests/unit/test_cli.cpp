// The command line as a user meets it: exit codes and messages of the interface (docs/interface.md §2).
#include <gtest/gtest.h>

#include "support/command.hpp"

#include <sys/wait.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

using cmd::sinterdem;

class Cli : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() / ("sinterdem_cli_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    fs::path write(const std::string& name, const std::string& text) {
        std::ofstream(dir_ / name) << text;
        return dir_ / name;
    }
    // Two particles resting on a floor for a few steps.
    fs::path small_case(const std::string& extra = "") {
        write("p.csv", "id,material,x,y,z,radius\n1,m,0,0,1e-3,1e-3\n2,m,3e-3,0,1e-3,1e-3\n");
        return write("case.toml", cmd::floor_case_head() + R"([[stage]]
name = "settle"
duration = 1e-5
[output]
track = [1]
)" + extra);
    }
    fs::path dir_;
};

TEST_F(Cli, VersionExitsZero) {
    const cmd::Result r = sinterdem("--version");
    EXPECT_EQ(r.code, 0);
    EXPECT_NE(r.output.find("sinterdem"), std::string::npos);
}

TEST_F(Cli, UnknownOptionIsUsageError) {
    EXPECT_EQ(sinterdem("run --no-such-option x.toml --out y").code, 2);
    EXPECT_EQ(sinterdem("frobnicate").code, 2);
}

TEST_F(Cli, MissingCaseFileNamesIt) {
    const cmd::Result r = sinterdem("check " + (dir_ / "absent.toml").string());
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.output.find("absent.toml"), std::string::npos);
}

TEST_F(Cli, BadValueNamesFileLineKeyAndRange) {
    const fs::path c = small_case();
    std::string text;
    {
        std::ifstream in(c);
        text.assign(std::istreambuf_iterator<char>(in), {});
    }
    text.replace(text.find("poisson_ratio = 0.3"), 19, "poisson_ratio = 0.7");
    write("case.toml", text);
    const cmd::Result r = sinterdem("check " + c.string());
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.output.find("case.toml:7"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("poisson_ratio"), std::string::npos) << r.output;
}

TEST_F(Cli, RunWritesTheOutputsAndRefusesToOverwrite) {
    const fs::path c = small_case();
    const fs::path out = dir_ / "out";
    const cmd::Result r = sinterdem("run " + c.string() + " --out " + out.string() + " --quiet");
    ASSERT_EQ(r.code, 0) << r.output;
    for (const char* f :
         {"history.csv", "track.csv", "summary.json", "case.toml", "snapshots/settle/particles.csv",
          "snapshots/settle/necks.csv", "snapshots/settle/particles.vtu", "snapshots/settle/necks.vtu"})
        EXPECT_TRUE(fs::exists(out / f)) << f;
    // The resolved case is itself a valid case.
    EXPECT_EQ(sinterdem("check " + (out / "case.toml").string()).code, 0);
    // A second run into the same folder is refused without --force, and allowed with it.
    const cmd::Result again = sinterdem("run " + c.string() + " --out " + out.string() + " --quiet");
    EXPECT_EQ(again.code, 2);
    EXPECT_NE(again.output.find("--force"), std::string::npos);
    std::ofstream(out / "notes.txt") << "mine";
    EXPECT_EQ(sinterdem("run " + c.string() + " --out " + out.string() + " --quiet --force").code, 0);
    EXPECT_TRUE(fs::exists(out / "notes.txt"));  // never deletes what it did not write
}

TEST_F(Cli, HistoryHasTheDocumentedColumns) {
    const fs::path c = small_case();
    const fs::path out = dir_ / "out";
    ASSERT_EQ(sinterdem("run " + c.string() + " --out " + out.string() + " --quiet").code, 0);
    std::ifstream in(out / "history.csv");
    std::string header;
    std::getline(in, header);
    std::set<std::string> columns;
    std::stringstream fields(header);
    for (std::string f; std::getline(fields, f, ',');) columns.insert(f);
    for (const char* col : {"time",
                            "step",
                            "stage",
                            "temperature",
                            "relative_density",
                            "sxx",
                            "syy",
                            "szz",
                            "sxy",
                            "sxz",
                            "syz",
                            "sxx_sint",
                            "syy_sint",
                            "szz_sint",
                            "sxx_ve",
                            "syy_ve",
                            "szz_ve",
                            "kinetic_energy",
                            "contacts",
                            "necks"})
        EXPECT_TRUE(columns.count(col)) << col;
    std::ifstream tin(out / "track.csv");
    std::getline(tin, header);
    EXPECT_EQ(header, "time,step,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz");
}

}  // namespace
