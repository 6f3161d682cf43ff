// Bad command lines and bad input files through the binary: always exit 2, with a message that
// names the option or the file (docs/interface.md §2).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/command.hpp"
#include "support/test_dir.hpp"

namespace {

namespace fs = std::filesystem;

class CliInput : public ::testing::Test {
  protected:
    void SetUp() override {
        std::ofstream(dir_ / "p.csv") << "id,material,x,y,z,radius\n1,m,0,0,1e-3,1e-3\n";
        std::ofstream(dir_ / "case.toml")
            << cmd::floor_case_head() << "[[stage]]\nname = \"s\"\nduration = 1e-6\n";
    }
    std::string path(const std::string& name) const { return (dir_ / name).string(); }

    // Exit code 2 and `part` in the output.
    void expect_usage_error(const std::string& args, const std::string& part) const {
        const cmd::Result r = cmd::sinterdem(args);
        EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
        EXPECT_NE(r.output.find(part), std::string::npos) << args << "\n" << r.output;
    }

    support::TestDir dir_{"sinterdem_cli_input"};
};

TEST_F(CliInput, UnknownOptionsOfEveryCommand) {
    const std::string c = path("case.toml"), out = path("out");
    expect_usage_error("--bogus", "--bogus");
    expect_usage_error("check " + c + " --bogus", "--bogus");
    expect_usage_error("run " + c + " --out " + out + " --bogus", "--bogus");
    expect_usage_error("generate " + c + " --out " + out + " --bogus", "--bogus");
    expect_usage_error("report " + out + " --bogus", "--bogus");
    expect_usage_error("sweep " + c + " --out " + out + " --vary simulation.seed=1,2 --bogus", "--bogus");
    EXPECT_FALSE(fs::exists(out));  // nothing was run
}

TEST_F(CliInput, BadArgumentsOfKnownOptions) {
    const std::string c = path("case.toml"), out = path("out");
    expect_usage_error("run " + c, "--out");  // required option missing
    expect_usage_error("run " + c + " --out " + out + " --threads two", "--threads");
    expect_usage_error("run " + c + " --out " + out + " --threads -1", "--threads");
    expect_usage_error("check " + c + " " + path("other.toml"), "other.toml");  // one case only
    expect_usage_error("check " + c + " --set", "--set");
    expect_usage_error("check " + c + " --set simulation.seed", "expected KEY=VALUE");
    expect_usage_error("check", "case");
}

TEST_F(CliInput, MissingAndBadFilesNameThem) {
    expect_usage_error("check " + path("absent.toml"), "absent.toml: the case file does not exist");
    expect_usage_error("check " + dir_.path().string(), "this is a folder");
    fs::remove(dir_ / "p.csv");
    expect_usage_error("check " + path("case.toml"), "cannot read the particle file '" + path("p.csv") + "'");
    std::ofstream(dir_ / "p.csv") << "id,material,x,y,z,radius\n1,m,0,0,-1e-3,1e-3\n";
    expect_usage_error("check " + path("case.toml"), path("p.csv") +
                                                         ":2: particle 1 at [0, 0, -0.001] lies outside "
                                                         "the plane wall 'floor'");
    std::ofstream(dir_ / "p.csv") << "id,material,x,y,z,radius\n1,m,0,0,1e-3\n";
    expect_usage_error("check " + path("case.toml"), path("p.csv") + ":2: expected 6 comma-separated fields");
    std::ofstream(dir_ / "case.toml") << "[simulation\n";
    expect_usage_error("check " + path("case.toml"), path("case.toml") + ":1: TOML syntax error");
    expect_usage_error("report " + path("absent"), "absent");
}

}  // namespace
