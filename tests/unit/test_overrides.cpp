// Command-line overrides of case keys (--set KEY=VALUE): addressing, value parsing, validation
// by the normal reader, messages that name the option, and the record in the resolved case.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sinterdem/core/error.hpp"
#include "sinterdem/io/case_reader.hpp"
#include "sinterdem/io/case_writer.hpp"
#include "support/case_text.hpp"
#include "support/test_dir.hpp"

namespace sdem {
namespace {

namespace fs = std::filesystem;

const std::string kCase =
    "[simulation]\ntime_step = 1e-6\n\n" + casetext::niAl() + casetext::rigid_steel() +
    casetext::interaction("NiAl", "NiAl") + casetext::interaction("NiAl", "steel", "0.1") +
    casetext::particle_file("p.csv") + casetext::floor_plane() +
    casetext::plane("punch", "[0.0, 0.0, 1e-3]", "[0.0, 0.0, -1.0]", "steel", "area = 1e-6\n") +
    R"toml([[stage]]
name = "loading"
duration = 1.0
walls.punch = { pressure = [0.0, 30e6] }

[[stage]]
name = "sintering"
duration = 2.0
temperature = 1673.0
)toml";

class Overrides : public ::testing::Test {
  protected:
    void SetUp() override {
        std::ofstream(dir_ / "p.csv")
            << "id,material,x,y,z,radius\n1,NiAl,0,0,2e-4,1e-4\n2,NiAl,3e-4,0,2e-4,1e-4\n";
    }

    Case parse(const std::vector<std::string>& sets, const std::string& text = kCase) {
        return parse_case(text, (dir_ / "case.toml").string(), dir_.path().string(), sets);
    }
    // The message of the InputError that the overrides cause ("" if none).
    std::string error(const std::vector<std::string>& sets, const std::string& text = kCase) {
        try {
            parse(sets, text);
        } catch (const InputError& e) {
            return e.what();
        }
        return "";
    }

    support::TestDir dir_{"sinterdem_overrides"};
};

bool has(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

TEST_F(Overrides, NoOverridesIsThePlainReader) {
    const Case a = parse({});
    const Case b = parse_case(kCase, (dir_ / "case.toml").string(), dir_.path().string());
    EXPECT_EQ(a.stages.size(), b.stages.size());
    EXPECT_TRUE(a.overrides.empty());
    EXPECT_EQ(case_to_toml(a), case_to_toml(b));
}

TEST_F(Overrides, ScalarsInPlainTables) {
    const Case c = parse({"simulation.threads=2", "simulation.time_step=2.5e-7", "simulation.seed = 7"});
    EXPECT_EQ(c.simulation.threads, 2);
    EXPECT_EQ(c.simulation.time_step, 2.5e-7);
    EXPECT_EQ(c.simulation.seed, 7u);
    EXPECT_EQ(c.overrides, (std::vector<std::string>{"simulation.threads=2", "simulation.time_step=2.5e-7",
                                                     "simulation.seed = 7"}));
}

TEST_F(Overrides, ArraysOfTablesByNameOrIndex) {
    const Case c = parse({"stage.sintering.temperature=1573", "material.NiAl.density=6000",
                          "interaction.1.friction=0.25", "wall.1.area=2e-6", "stage.0.duration=0.5"});
    EXPECT_EQ(c.stages[1].temperature_start, 1573.0);
    EXPECT_EQ(c.stages[1].temperature_end, 1573.0);
    EXPECT_EQ(c.materials[0].density, 6000.0);
    EXPECT_EQ(c.interactions[1].friction, 0.25);
    EXPECT_EQ(c.walls[1].area, 2e-6);
    EXPECT_EQ(c.stages[0].duration, 0.5);
    // Integers are numbers, as in the file.
    EXPECT_EQ(parse({"material.NiAl.density=6000.5"}).materials[0].density, 6000.5);
}

TEST_F(Overrides, ArrayAndTableValues) {
    const Case c = parse({"stage.loading.walls.punch.pressure=[0.0, 20e6]",
                          "stage.sintering.temperature=[1673, 1573]", "simulation.gravity=[0, 0, -9.81]"});
    const WallControl& w = c.stages[0].walls.at("punch");
    EXPECT_EQ(w.mode, WallControl::Mode::Pressure);
    EXPECT_EQ(w.pressure_start, 0.0);
    EXPECT_EQ(w.pressure_end, 20e6);
    EXPECT_EQ(c.stages[1].temperature_end, 1573.0);
    EXPECT_EQ(c.simulation.gravity.z, -9.81);

    // An element of a plain array, and a whole inline table that replaces a wall control.
    const Case d = parse({"simulation.gravity=[0, 0, -9.81]", "simulation.gravity.2=-1.5",
                          "stage.loading.walls.punch={ velocity = [0, 0, -1e-3] }"});
    EXPECT_EQ(d.simulation.gravity.z, -1.5);
    EXPECT_EQ(d.stages[0].walls.at("punch").mode, WallControl::Mode::Velocity);
    EXPECT_EQ(d.stages[0].walls.at("punch").velocity.z, -1e-3);
}

TEST_F(Overrides, MissingTablesAreCreated) {
    // No [output] and no walls in stage "sintering": both appear.
    const Case c = parse({"output.history_every=0.25", "stage.sintering.walls.punch.pressure=10e6"});
    EXPECT_EQ(c.output.history_every, 0.25);
    EXPECT_EQ(c.stages[1].walls.at("punch").pressure_start, 10e6);
}

TEST_F(Overrides, BareWordsAreStrings) {
    const Case c =
        parse({"simulation.time_step=auto", "output.snapshots=none", "simulation.mass_scaling=\"auto\""});
    EXPECT_FALSE(c.simulation.time_step.has_value());
    EXPECT_FALSE(c.simulation.mass_scaling.has_value());
    EXPECT_FALSE(c.output.snapshots);
}

TEST_F(Overrides, LaterOverridesWin) {
    EXPECT_EQ(parse({"simulation.threads=2", "simulation.threads=3"}).simulation.threads, 3);
}

TEST_F(Overrides, QuotedSegmentsMayHoldDots) {
    const std::string text = [] {
        std::string t = kCase;
        t.replace(t.find("name = \"sintering\""), 18, "name = \"hot.press\"");
        return t;
    }();
    EXPECT_EQ(parse({"stage.\"hot.press\".duration=4"}, text).stages[1].duration, 4.0);
}

TEST_F(Overrides, PhasesAreAddressedByMaterial) {
    std::string text = kCase;
    const std::string file = "[particles]\nfile = \"p.csv\"\n";
    text.replace(text.find(file), file.size(), R"toml([particles.generate]
container = "box"
count = 20
[[particles.generate.phase]]
material = "NiAl"
size = { distribution = "lognormal", median_diameter = 10e-6, sigma_ln = 0.3, min_diameter = 5e-6, max_diameter = 20e-6 }
)toml");
    text = "[domain]\nmin = [0.0, 0.0, 0.0]\nmax = [1e-4, 1e-4, 1e-4]\n" + text;
    const Case c = parse(
        {"particles.generate.phase.NiAl.size.median_diameter=12e-6", "particles.generate.count=30"}, text);
    EXPECT_EQ(c.particles.generate->phases.at(0).size.median_diameter, 12e-6);
    EXPECT_EQ(c.particles.generate->count, 30);
}

TEST_F(Overrides, UnknownKeysNameTheOption) {
    std::string e = error({"simulation.thread=2"});
    EXPECT_TRUE(has(e, "--set simulation.thread=2")) << e;
    EXPECT_TRUE(has(e, "unknown key")) << e;
    EXPECT_TRUE(has(e, "threads")) << e;  // the allowed keys are listed

    e = error({"foo.bar=1"});
    EXPECT_TRUE(has(e, "--set foo.bar=1") && has(e, "unknown key")) << e;

    e = error({"stage.sinter.temperature=1573"});
    EXPECT_TRUE(has(e, "--set stage.sinter.temperature=1573")) << e;
    EXPECT_TRUE(has(e, "'sinter'") && has(e, "'loading'") && has(e, "'sintering'")) << e;

    e = error({"interaction.NiAl.friction=1"});
    EXPECT_TRUE(has(e, "index")) << e;

    e = error({"stage.5.duration=1"});
    EXPECT_TRUE(has(e, "out of range") && has(e, "2 elements")) << e;

    e = error({"simulation.time_step.x=1"});
    EXPECT_TRUE(has(e, "'simulation.time_step' is a value")) << e;
    e = error({"simulation.threads.x=1"});  // absent, so made a table: the reader wants an integer
    EXPECT_TRUE(has(e, "--set simulation.threads.x=1") && has(e, "expected an integer")) << e;
}

TEST_F(Overrides, BadValuesNameTheOptionAndWhatWasExpected) {
    std::string e = error({"stage.sintering.temperature=-5"});
    EXPECT_TRUE(has(e, "--set stage.sintering.temperature=-5")) << e;
    EXPECT_TRUE(has(e, "stage[1].temperature")) << e;  // the key, as the reader names it
    EXPECT_TRUE(has(e, "expected a finite number > 0")) << e;

    e = error({"simulation.threads=2.5"});
    EXPECT_TRUE(has(e, "expected an integer")) << e;

    e = error({"material.NiAl.density=[1"});
    EXPECT_TRUE(has(e, "not valid TOML") && has(e, "expected a TOML value")) << e;
    // Non-ASCII only inside strings, as in the file.
    e = error({"material.NiAl.density=5é"});
    EXPECT_TRUE(has(e, "--set material.NiAl.density=5é: the value is not valid TOML (the character U+00E9"))
        << e;
    EXPECT_EQ(parse({"stage.loading.name=\"lädt\""}).stages[0].name, "lädt");
    e = error({"material.NiAl.density=3\"é\""});  // a value, not a key: the quote opens no string
    EXPECT_TRUE(has(e, "the character U+00E9")) << e;

    e = error({"material.NiAl.poisson_ratio=0.7"});
    EXPECT_TRUE(has(e, "--set material.NiAl.poisson_ratio=0.7") && has(e, "material[0].poisson_ratio")) << e;

    // A conflict the override creates is the option's too.
    e = error({"stage.loading.walls.punch.velocity=[0, 0, 0]"});
    EXPECT_TRUE(has(e, "--set stage.loading.walls.punch.velocity") && has(e, "exactly one of")) << e;

    e = error({"simulation.threads"});
    EXPECT_TRUE(has(e, "expected KEY=VALUE")) << e;
    e = error({"simulation..threads=1"});
    EXPECT_TRUE(has(e, "empty segment")) << e;
    e = error({"simulation.threads="});
    EXPECT_TRUE(has(e, "the value is empty")) << e;
}

TEST_F(Overrides, FileErrorsStillNameTheFile) {
    std::string text = kCase;
    text.replace(text.find("poisson_ratio = 0.34"), 20, "poisson_ratio = 0.74");
    const std::string e = error({"simulation.threads=2"}, text);
    EXPECT_TRUE(has(e, "case.toml:")) << e;
    EXPECT_FALSE(has(e, "--set")) << e;
}

TEST_F(Overrides, RecordedInTheResolvedCase) {
    const Case c = parse({"stage.sintering.temperature=1573", "simulation.threads=2"});
    const std::string text = case_to_toml(c);
    EXPECT_TRUE(has(text, "# --set stage.sintering.temperature=1573\n")) << text;
    EXPECT_TRUE(has(text, "# --set simulation.threads=2\n")) << text;
    // The resolved case carries the overridden values itself.
    const Case back = parse_case(text, (dir_ / "resolved.toml").string(), dir_.path().string());
    EXPECT_EQ(back.stages[1].temperature_start, 1573.0);
    EXPECT_EQ(back.simulation.threads, 2);
}

TEST_F(Overrides, ReadCaseFromFileAndOptionName) {
    std::ofstream(dir_ / "case.toml") << kCase;
    const std::string path = (dir_ / "case.toml").string();
    EXPECT_EQ(read_case(path, {"stage.loading.duration=3"}).stages[0].duration, 3.0);
    EXPECT_EQ(read_case(path).stages[0].duration, 1.0);
    try {
        read_case(path, {"stage.loading.duration=0"}, "--vary");
        FAIL() << "expected an InputError";
    } catch (const InputError& e) {
        EXPECT_TRUE(has(e.what(), "--vary stage.loading.duration=0")) << e.what();
    }
}

// case_number: the value a --set key has in the file (after overrides), as calibrate's start.
TEST_F(Overrides, CaseNumberReadsTheValueAKeyAddresses) {
    const std::string path = (dir_ / "case.toml").string();
    std::ofstream(path) << kCase;
    EXPECT_EQ(case_number(path, {}, "material.NiAl.density"), 5910.0);
    EXPECT_EQ(case_number(path, {}, "stage.sintering.temperature"), 1673.0);
    EXPECT_EQ(case_number(path, {}, "stage.loading.walls.punch.pressure.1"), 30e6);  // an array element
    EXPECT_EQ(case_number(path, {"material.NiAl.density=6000.0"}, "material.NiAl.density"), 6000.0);
    EXPECT_EQ(case_number(path, {}, "simulation.seed"), std::nullopt);  // left to its default
    auto message = [&](const std::string& key) {
        try {
            case_number(path, {}, key);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_TRUE(has(message("material.NiAl.name"), "expected a number")) << message("material.NiAl.name");
    EXPECT_TRUE(has(message("material.Cu.density"), "no [[material]] is named 'Cu'"))
        << message("material.Cu.density");
    EXPECT_TRUE(has(message("stage.loading.walls.punch.pressure.2"), "out of range"));
}

}  // namespace
}  // namespace sdem
