// Output plumbing: atomic writes, append logs, the run-folder guard, VTU and CSV formatting.
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sinterdem/core/error.hpp"
#include "sinterdem/output/atomic_file.hpp"
#include "sinterdem/output/csv.hpp"
#include "sinterdem/output/run_folder.hpp"
#include "sinterdem/output/vtu.hpp"

namespace fs = std::filesystem;
using namespace sdem;

namespace {

// A scratch folder per test, removed afterwards.
class ScratchDir {
  public:
    ScratchDir() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path_ = fs::temp_directory_path() /
                fmt::format("sdem_output_io_{}_{}_{}", info->test_suite_name(), info->name(), ::getpid());
        fs::remove_all(path_);
        fs::create_directories(path_);
    }
    ~ScratchDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    const fs::path& path() const { return path_; }

  private:
    fs::path path_;
};

std::string read_text(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

void write_text(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
}

std::vector<std::string> folder_names(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
    return names;
}

// --- A tiny XML checker for the VTU files --------------------------------------------------

struct XmlArray {
    std::map<std::string, std::string> attrs;
    std::size_t value_count = 0;
    std::string parent;  // PointData, CellData, Points or Cells
};

struct VtuInfo {
    std::string root_type;
    long points = -1;
    long cells = -1;
    std::vector<XmlArray> arrays;
};

std::map<std::string, std::string> parse_attrs(const std::string& tag) {
    std::map<std::string, std::string> attrs;
    std::size_t i = tag.find_first_of(" \t\n");
    while (i != std::string::npos && i < tag.size()) {
        const std::size_t eq = tag.find('=', i);
        if (eq == std::string::npos) break;
        std::string key = tag.substr(i, eq - i);
        key.erase(0, key.find_first_not_of(" \t\n"));
        const std::size_t q1 = tag.find('"', eq);
        const std::size_t q2 = tag.find('"', q1 + 1);
        if (q1 == std::string::npos || q2 == std::string::npos) {
            ADD_FAILURE() << "bad attribute in <" << tag << ">";
            break;
        }
        attrs[key] = tag.substr(q1 + 1, q2 - q1 - 1);
        i = q2 + 1;
    }
    return attrs;
}

// Checks tag balance and collects the DataArrays with their number of whitespace-separated values.
VtuInfo parse_vtu(const std::string& xml) {
    VtuInfo info;
    std::vector<std::string> stack;
    std::size_t pos = 0;
    XmlArray* open_array = nullptr;
    while (true) {
        const std::size_t lt = xml.find('<', pos);
        const std::string text = xml.substr(pos, lt == std::string::npos ? std::string::npos : lt - pos);
        if (open_array) {
            std::istringstream words(text);
            std::string w;
            while (words >> w) ++open_array->value_count;
        } else {
            EXPECT_EQ(text.find_first_not_of(" \t\n"), std::string::npos) << "stray text: " << text;
        }
        if (lt == std::string::npos) break;
        const std::size_t gt = xml.find('>', lt);
        EXPECT_NE(gt, std::string::npos);
        if (gt == std::string::npos) break;
        std::string tag = xml.substr(lt + 1, gt - lt - 1);
        pos = gt + 1;
        if (tag.starts_with("?")) continue;
        if (tag.starts_with("/")) {
            const std::string name = tag.substr(1);
            EXPECT_FALSE(stack.empty()) << "unbalanced </" << name << ">";
            if (stack.empty()) break;
            EXPECT_EQ(stack.back(), name);
            stack.pop_back();
            open_array = nullptr;
            continue;
        }
        const bool self_closing = tag.ends_with("/");
        if (self_closing) tag.pop_back();
        const std::string name = tag.substr(0, tag.find_first_of(" \t\n"));
        const auto attrs = parse_attrs(tag);
        if (name == "VTKFile") info.root_type = attrs.count("type") ? attrs.at("type") : "";
        if (name == "Piece") {
            info.points = std::stol(attrs.at("NumberOfPoints"));
            info.cells = std::stol(attrs.at("NumberOfCells"));
        }
        if (name == "DataArray") {
            info.arrays.push_back({attrs, 0, stack.empty() ? "" : stack.back()});
            if (!self_closing) open_array = &info.arrays.back();
        }
        if (!self_closing) stack.push_back(name);
    }
    EXPECT_TRUE(stack.empty()) << "unclosed tags";
    return info;
}

const XmlArray* find_array(const VtuInfo& info, const std::string& name) {
    for (const auto& a : info.arrays) {
        if (a.attrs.count("Name") && a.attrs.at("Name") == name) return &a;
    }
    return nullptr;
}

// Every DataArray holds tuples × components values for its section.
void expect_consistent(const VtuInfo& info, long nodes_per_cell) {
    EXPECT_EQ(info.root_type, "UnstructuredGrid");
    ASSERT_GE(info.points, 0);
    ASSERT_GE(info.cells, 0);
    for (const auto& a : info.arrays) {
        const std::string name = a.attrs.at("Name");
        EXPECT_EQ(a.attrs.at("format"), "ascii") << name;
        const long comps =
            a.attrs.count("NumberOfComponents") ? std::stol(a.attrs.at("NumberOfComponents")) : 1;
        long expected = 0;
        if (a.parent == "PointData" || a.parent == "Points")
            expected = info.points * comps;
        else if (a.parent == "CellData")
            expected = info.cells * comps;
        else if (name == "connectivity")
            expected = info.cells * nodes_per_cell;
        else
            expected = info.cells;  // offsets, types
        EXPECT_EQ(static_cast<long>(a.value_count), expected) << "DataArray " << name << " in " << a.parent;
    }
    for (const char* required : {"Points", "connectivity", "offsets", "types"}) {
        EXPECT_NE(find_array(info, required), nullptr) << required;
    }
}

bool python_vtk_available() {
    return std::system("/usr/bin/python3 -c 'import vtk' >/dev/null 2>&1") == 0;
}

}  // namespace

// --- Atomic writes and append logs ---------------------------------------------------------

TEST(AtomicFile, ReplacesContentAndLeavesNoTemporary) {
    ScratchDir tmp;
    const fs::path file = tmp.path() / "summary.json";
    write_file_atomically(file, "first version, rather long\n");
    EXPECT_EQ(read_text(file), "first version, rather long\n");
    write_file_atomically(file, "second\n");
    EXPECT_EQ(read_text(file), "second\n");
    write_file_atomically(file, "");
    EXPECT_EQ(read_text(file), "");
    EXPECT_EQ(folder_names(tmp.path()), std::vector<std::string>{"summary.json"});
}

TEST(AtomicFile, FailureNamesThePath) {
    ScratchDir tmp;
    const fs::path file = tmp.path() / "missing_folder" / "x.txt";
    try {
        write_file_atomically(file, "x");
        FAIL() << "expected RuntimeFailure";
    } catch (const RuntimeFailure& e) {
        EXPECT_NE(std::string(e.what()).find("missing_folder"), std::string::npos) << e.what();
    }
}

TEST(AtomicFileAppendLog, WritesHeaderAndRowsAndResumes) {
    ScratchDir tmp;
    const fs::path file = tmp.path() / "history.csv";
    std::uintmax_t after_first = 0;
    {
        AppendLog log;
        log.open(file, join_header({"time", "step"}));
        log.append("0,0\n");
        log.flush();
        EXPECT_EQ(read_text(file), "time,step\n0,0\n");
        after_first = log.size();
        EXPECT_EQ(after_first, fs::file_size(file));
        log.append("1,10\n");
    }  // destructor closes and flushes
    EXPECT_EQ(read_text(file), "time,step\n0,0\n1,10\n");

    {
        AppendLog log;
        log.reopen_for_resume(file, after_first);
        EXPECT_EQ(read_text(file), "time,step\n0,0\n");
        log.append("1,10\n2,20\n");
        log.close();
        EXPECT_FALSE(log.is_open());
    }
    EXPECT_EQ(read_text(file), "time,step\n0,0\n1,10\n2,20\n");

    // Opening anew starts a new log.
    AppendLog again;
    again.open(file, "a,b\n");
    again.flush();
    EXPECT_EQ(read_text(file), "a,b\n");

    AppendLog too_short;
    EXPECT_THROW(too_short.reopen_for_resume(file, 1000), InputError);
    EXPECT_THROW(too_short.reopen_for_resume(tmp.path() / "none.csv", 0), InputError);
}

// --- Run folder guard ----------------------------------------------------------------------

TEST(RunFolder, FreshFolderIsCreatedAndClaimed) {
    ScratchDir tmp;
    const fs::path dir = tmp.path() / "a" / "b";
    RunFolder folder = RunFolder::prepare(dir, false, false);
    EXPECT_TRUE(fs::is_directory(dir));
    EXPECT_TRUE(fs::exists(dir / RunFolder::kManifestName));
    EXPECT_EQ(folder.path("history.csv"), dir / "history.csv");

    // An existing folder without results (the user's own files) is accepted too.
    const fs::path own = tmp.path() / "own";
    write_text(own / "notes.txt", "mine");
    EXPECT_NO_THROW(RunFolder::prepare(own, false, false));
    EXPECT_EQ(read_text(own / "notes.txt"), "mine");
}

TEST(RunFolder, RefusesAFolderWithResults) {
    ScratchDir tmp;
    for (const char* name : {"history.csv", "summary.json", "track.csv", "case.toml"}) {
        const fs::path dir = tmp.path() / fmt::format("with_{}", name);
        write_text(dir / name, "x");
        try {
            RunFolder::prepare(dir, false, false);
            FAIL() << "expected InputError for " << name;
        } catch (const InputError& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(dir.string()), std::string::npos) << msg;
            EXPECT_NE(msg.find("--force"), std::string::npos) << msg;
            EXPECT_NE(msg.find("--resume"), std::string::npos) << msg;
        }
        EXPECT_EQ(read_text(dir / name), "x");
    }
    const fs::path snap = tmp.path() / "with_snapshots";
    fs::create_directories(snap / "snapshots");
    EXPECT_THROW(RunFolder::prepare(snap, false, false), InputError);

    // A previous run of ours that wrote something; an empty claim (a start refused or killed
    // before its first output) is no result.
    const fs::path ours = tmp.path() / "ours";
    RunFolder::prepare(ours, false, false);
    EXPECT_FALSE(RunFolder::holds_results(ours));
    RunFolder::prepare(ours, false, false).record("notes.csv");
    EXPECT_TRUE(RunFolder::holds_results(ours));
    EXPECT_THROW(RunFolder::prepare(ours, false, false), InputError);
    EXPECT_THROW(RunFolder::prepare(ours, true, true), InputError);
    // An unreadable manifest counts as results: it may list files.
    const fs::path damaged = tmp.path() / "damaged";
    write_text(damaged / RunFolder::kManifestName, "{ not json");
    EXPECT_THROW(RunFolder::prepare(damaged, false, false), InputError);

    write_text(tmp.path() / "plain_file", "x");
    EXPECT_THROW(RunFolder::prepare(tmp.path() / "plain_file", false, false), InputError);
}

TEST(RunFolder, OneProcessAtATimeHoldsAFolder) {
    ScratchDir tmp;
    const fs::path dir = tmp.path() / "out";
    {
        RunFolder first = RunFolder::prepare(dir, false, false);
        // Even --force and --resume wait for the holder to end.
        for (auto [force, resume] : {std::pair{false, false}, {true, false}, {false, true}}) {
            try {
                RunFolder::prepare(dir, force, resume);
                FAIL() << "a held folder was claimed again";
            } catch (const InputError& e) {
                EXPECT_NE(std::string(e.what()).find(dir.string() + " is in use"), std::string::npos)
                    << e.what();
            }
        }
        EXPECT_FALSE(FolderLock::try_lock(dir).has_value());
        RunFolder moved = std::move(first);  // the lock goes with the folder
        EXPECT_FALSE(FolderLock::try_lock(dir).has_value());
    }
    EXPECT_TRUE(FolderLock::try_lock(dir).has_value());
    EXPECT_NO_THROW(RunFolder::prepare(dir, false, false));
}

TEST(RunFolder, TheRunsInputsAreNeverReplacedNorDeleted) {
    ScratchDir tmp;
    const fs::path dir = tmp.path() / "out";
    {
        RunFolder first = RunFolder::prepare(dir, false, false);
        write_text(first.path("specimen.csv"), "s");
        first.record("specimen.csv");
        write_text(first.path("mine/p.csv"), "p");
        first.record("mine/p.csv");
    }
    write_text(dir / "user.csv", "u");
    // Listed: --force would delete it. A result name: the run would write over it.
    for (const char* name : {"specimen.csv", "mine/p.csv", "case.toml", "snapshots/a/particles.csv"}) {
        try {
            RunFolder::prepare(dir, true, false, {{"the particle file", dir / name}});
            FAIL() << name;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("the particle file " + (dir / name).string()),
                      std::string::npos)
                << e.what();
        }
    }
    EXPECT_EQ(read_text(dir / "specimen.csv"), "s");
    EXPECT_EQ(read_text(dir / "mine/p.csv"), "p");
    // A path through a symbolic link is the same file.
    fs::create_directory_symlink(dir, tmp.path() / "link");
    EXPECT_THROW(
        RunFolder::prepare(dir, true, false, {{"the case file", tmp.path() / "link" / "specimen.csv"}}),
        InputError);
    // --resume writes over no input; an unlisted file of the user's is no concern of --force.
    EXPECT_NO_THROW(RunFolder::prepare(dir, false, true, {{"the particle file", dir / "specimen.csv"}}));
    EXPECT_NO_THROW(RunFolder::prepare(dir, true, false, {{"the particle file", dir / "user.csv"}}));
    EXPECT_EQ(read_text(dir / "user.csv"), "u");
}

TEST(RunFolder, ForceRemovesOnlyListedFiles) {
    ScratchDir tmp;
    const fs::path dir = tmp.path() / "out";
    {
        RunFolder first = RunFolder::prepare(dir, false, false);
        write_text(first.path("history.csv"), "h");
        first.record("history.csv");
        write_text(first.path("snapshots/loading/particles.csv"), "p");
        first.record("snapshots/loading/particles.csv");
        first.record("snapshots/loading/particles.csv");  // twice is harmless
        EXPECT_EQ(first.files().size(), 2u);
        EXPECT_THROW(first.record("../escape.txt"), std::invalid_argument);
        EXPECT_THROW(first.record(tmp.path() / "abs.txt"), std::invalid_argument);
    }
    const auto manifest = nlohmann::json::parse(read_text(dir / RunFolder::kManifestName));
    EXPECT_EQ(manifest.at("program"), "sinterdem");
    EXPECT_TRUE(manifest.contains("version"));
    EXPECT_EQ(manifest.at("files"), nlohmann::json({"history.csv", "snapshots/loading/particles.csv"}));

    write_text(dir / "notes.txt", "mine");
    write_text(dir / "snapshots/mine/keep.csv", "mine");
    write_text(dir / "summary.json", "not recorded");
    write_text(tmp.path() / "outside.txt", "outside");

    RunFolder second = RunFolder::prepare(dir, true, false);
    EXPECT_FALSE(fs::exists(dir / "history.csv"));
    EXPECT_FALSE(fs::exists(dir / "snapshots/loading"));  // emptied folder of ours goes too
    EXPECT_EQ(read_text(dir / "notes.txt"), "mine");
    EXPECT_EQ(read_text(dir / "snapshots/mine/keep.csv"), "mine");
    EXPECT_EQ(read_text(dir / "summary.json"), "not recorded");
    EXPECT_EQ(read_text(tmp.path() / "outside.txt"), "outside");
    EXPECT_TRUE(second.files().empty());
    EXPECT_EQ(nlohmann::json::parse(read_text(dir / RunFolder::kManifestName)).at("files"),
              nlohmann::json::array());
}

TEST(RunFolder, ForceNeverFollowsAManifestOutOfTheFolder) {
    ScratchDir tmp;
    const fs::path dir = tmp.path() / "out";
    write_text(tmp.path() / "outside.txt", "outside");
    write_text(dir / "inside.txt", "inside");
    nlohmann::json j = {{"program", "sinterdem"},
                        {"version", "0"},
                        {"files", {"../outside.txt", (tmp.path() / "outside.txt").string(), "inside.txt"}}};
    write_text(dir / RunFolder::kManifestName, j.dump());
    RunFolder::prepare(dir, true, false);
    EXPECT_EQ(read_text(tmp.path() / "outside.txt"), "outside");
    EXPECT_FALSE(fs::exists(dir / "inside.txt"));
}

TEST(RunFolder, ResumeKeepsTheFileList) {
    ScratchDir tmp;
    const fs::path dir = tmp.path() / "out";
    {
        RunFolder first = RunFolder::prepare(dir, false, false);
        write_text(first.path("history.csv"), "h");
        first.record("history.csv");
    }
    RunFolder resumed = RunFolder::prepare(dir, false, true);
    EXPECT_EQ(read_text(dir / "history.csv"), "h");
    EXPECT_EQ(resumed.files(), std::vector<std::string>{"history.csv"});
    resumed.record("track.csv");
    EXPECT_EQ(nlohmann::json::parse(read_text(dir / RunFolder::kManifestName)).at("files"),
              nlohmann::json({"history.csv", "track.csv"}));

    write_text(dir / RunFolder::kManifestName, "{ not json");
    EXPECT_THROW(RunFolder::prepare(dir, false, true), InputError);
}

TEST(RunFolder, ForceAndResumeRemoveTemporariesOfInterruptedWritesOnly) {
    ScratchDir tmp;
    const fs::path dir = tmp.path() / "out";
    {
        RunFolder first = RunFolder::prepare(dir, false, false);
        write_text(first.path("checkpoint/checkpoint.bin"), "c");
        first.record("checkpoint/checkpoint.bin");
    }
    // What a kill between the write and the rename of an atomic write leaves.
    write_text(dir / "checkpoint/.checkpoint.bin.tmp.4242", "torn");
    write_text(dir / "..sinterdem-run.json.tmp.17", "torn");  // the manifest is itself a dot file
    // Look-alikes that are not ours.
    write_text(dir / "checkpoint/.checkpoint.bin.tmp.mine", "mine");
    write_text(dir / "checkpoint/notes.txt", "mine");
    write_text(dir / ".other.csv.tmp.5", "mine");

    RunFolder::prepare(dir, false, true);
    EXPECT_FALSE(fs::exists(dir / "checkpoint/.checkpoint.bin.tmp.4242"));
    EXPECT_FALSE(fs::exists(dir / "..sinterdem-run.json.tmp.17"));
    EXPECT_EQ(read_text(dir / "checkpoint/checkpoint.bin"), "c");
    EXPECT_EQ(read_text(dir / "checkpoint/.checkpoint.bin.tmp.mine"), "mine");
    EXPECT_EQ(read_text(dir / ".other.csv.tmp.5"), "mine");

    write_text(dir / "checkpoint/.checkpoint.bin.tmp.99", "torn");
    RunFolder::prepare(dir, true, false);
    EXPECT_FALSE(fs::exists(dir / "checkpoint/.checkpoint.bin.tmp.99"));
    EXPECT_FALSE(fs::exists(dir / "checkpoint/checkpoint.bin"));  // --force: the old run's checkpoint goes
    EXPECT_EQ(read_text(dir / "checkpoint/notes.txt"), "mine");
}

// --- VTU -----------------------------------------------------------------------------------

TEST(Vtu, PointsFileHasConsistentCounts) {
    const std::vector<Vec3> pts = {{0.0, 0.0, 0.0}, {1e-5, 2e-5, 3e-5}, {0.1, -0.2, 1.0 / 3.0}};
    std::vector<VtuField> fields = {{"radius", 1, {1e-6, 2e-6, 3e-6}},
                                    {"velocity", 3, std::vector<double>(9, 0.5)},
                                    {"stress", 9, std::vector<double>(27, -1e6)}};
    std::vector<VtuIntField> ints = {{"material", 1, {0, 1, 0}}, {"id", 1, {7, 8, 5000000000LL}}};
    const std::string xml = points_vtu(pts, fields, ints);
    EXPECT_NE(xml.find("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
                       "header_type=\"UInt64\">"),
              std::string::npos);
    const VtuInfo info = parse_vtu(xml);
    EXPECT_EQ(info.points, 3);
    EXPECT_EQ(info.cells, 3);
    expect_consistent(info, 1);
    ASSERT_NE(find_array(info, "stress"), nullptr);
    EXPECT_EQ(find_array(info, "stress")->attrs.at("NumberOfComponents"), "9");
    EXPECT_EQ(find_array(info, "material")->attrs.at("type"), "Int32");
    EXPECT_EQ(find_array(info, "id")->attrs.at("type"), "Int64");
    // Full precision: 1/3 is printed with all its digits.
    EXPECT_NE(xml.find(fmt::format("{}", 1.0 / 3.0)), std::string::npos);
    EXPECT_NE(xml.find(">\n          1 1 1\n"), std::string::npos);  // VTK_VERTEX types
}

TEST(Vtu, LinesFileHasConsistentCounts) {
    const std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    const std::vector<std::array<std::int64_t, 2>> lines = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 2}};
    std::vector<VtuField> fields = {{"neck_radius", 1, {1, 2, 3, 4, 5}},
                                    {"normal", 3, std::vector<double>(15, 1.0)}};
    const VtuInfo info = parse_vtu(lines_vtu(pts, lines, fields, {{"i", 1, {0, 1, 2, 3, 0}}}));
    EXPECT_EQ(info.points, 4);
    EXPECT_EQ(info.cells, 5);
    expect_consistent(info, 2);

    EXPECT_THROW(lines_vtu(pts, {{0, 4}}, {}), std::invalid_argument);
    EXPECT_THROW(lines_vtu(pts, lines, {{"bad", 1, {1.0}}}), std::invalid_argument);
    EXPECT_THROW(points_vtu(pts, {{"bad", 3, {1.0, 2.0, 3.0}}}), std::invalid_argument);
}

TEST(Vtu, EmptyInputsGiveValidFiles) {
    const VtuInfo p = parse_vtu(points_vtu({}, {{"radius", 1, {}}}));
    EXPECT_EQ(p.points, 0);
    EXPECT_EQ(p.cells, 0);
    expect_consistent(p, 1);
    const VtuInfo l = parse_vtu(lines_vtu({}, {}, {{"neck_radius", 1, {}}}));
    EXPECT_EQ(l.points, 0);
    EXPECT_EQ(l.cells, 0);
    expect_consistent(l, 2);
}

TEST(Vtu, FieldNamesAreEscaped) {
    const VtuInfo info = parse_vtu(points_vtu({{0, 0, 0}}, {{"a<b>&\"c\"", 1, {1.0}}}));
    EXPECT_NE(find_array(info, "a&lt;b&gt;&amp;&quot;c&quot;"), nullptr);
}

TEST(Vtu, ReadableByVtkWhenAvailable) {
    if (!python_vtk_available()) GTEST_SKIP() << "python3 vtk module not installed";
    ScratchDir tmp;
    const std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    write_file_atomically(tmp.path() / "p.vtu",
                          points_vtu(pts, {{"radius", 1, {1, 2, 3}}}, {{"material", 1, {0, 1, 2}}}));
    write_file_atomically(tmp.path() / "l.vtu", lines_vtu(pts, {{0, 1}, {1, 2}}, {{"r", 1, {1, 2}}}));
    write_file_atomically(tmp.path() / "e.vtu", points_vtu({}, {}));
    const std::string script = fmt::format(
        "import vtk,sys\n"
        "def rd(p):\n"
        "    r=vtk.vtkXMLUnstructuredGridReader(); r.SetFileName(p); r.Update(); return r.GetOutput()\n"
        "a=rd('{0}/p.vtu'); b=rd('{0}/l.vtu'); c=rd('{0}/e.vtu')\n"
        "ok=(a.GetNumberOfPoints()==3 and a.GetNumberOfCells()==3 and "
        "a.GetPointData().GetArray('radius').GetValue(2)==3"
        " and b.GetNumberOfCells()==2 and b.GetCellType(0)==3 and c.GetNumberOfPoints()==0)\n"
        "sys.exit(0 if ok else 1)\n",
        tmp.path().string());
    write_file_atomically(tmp.path() / "check.py", script);
    EXPECT_EQ(std::system(fmt::format("/usr/bin/python3 '{}'", (tmp.path() / "check.py").string()).c_str()),
              0);
}

// --- CSV -----------------------------------------------------------------------------------

TEST(Csv, DoublesRoundTripExactly) {
    std::vector<double> values = {0.0,
                                  -0.0,
                                  1.0,
                                  0.1,
                                  1.0 / 3.0,
                                  -2.5e-300,
                                  6.02214076e23,
                                  std::numeric_limits<double>::min(),
                                  std::numeric_limits<double>::denorm_min(),
                                  std::numeric_limits<double>::max(),
                                  std::numeric_limits<double>::epsilon(),
                                  183e9,
                                  1.2e-29};
    std::uint64_t state = 12345;
    for (int i = 0; i < 2000; ++i) {  // pseudo-random bit patterns over the whole finite range
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        const double d = std::bit_cast<double>(state);
        if (std::isfinite(d)) values.push_back(d);
    }
    std::string row;
    for (double v : values) csv_append(row, v);
    csv_end_row(row);

    std::size_t pos = 0;
    for (double v : values) {
        const std::size_t end = row.find_first_of(",\n", pos);
        ASSERT_NE(end, std::string::npos);
        const std::string field = row.substr(pos, end - pos);
        char* stop = nullptr;
        const double back = std::strtod(field.c_str(), &stop);
        EXPECT_EQ(*stop, '\0') << field;
        EXPECT_EQ(std::bit_cast<std::uint64_t>(back), std::bit_cast<std::uint64_t>(v)) << field;
        pos = end + 1;
    }
    EXPECT_EQ(pos, row.size());
}

TEST(Csv, IntegersStringsAndHeaders) {
    std::string row;
    csv_append(row, 42);
    csv_append(row, std::int64_t{-9000000000});
    csv_append(row, std::size_t{7});
    csv_append(row, "NiAl");
    csv_append(row, std::string("a,b"));
    csv_append(row, "say \"hi\"");
    csv_append(row, "two\nlines");
    csv_append(row, Vec3{1.5, -2.0, 0.25});
    csv_end_row(row);
    csv_append(row, "");
    csv_append(row, 1);
    csv_end_row(row);
    EXPECT_EQ(row, "42,-9000000000,7,NiAl,\"a,b\",\"say \"\"hi\"\"\",\"two\nlines\",1.5,-2,0.25\n\"\",1\n");

    EXPECT_EQ(join_header({"time", "step", "stage"}), "time,step,stage");
    EXPECT_EQ(join_header({}), "");

    std::string special;
    csv_append(special, std::numeric_limits<double>::infinity());
    csv_append(special, -std::numeric_limits<double>::infinity());
    csv_append(special, std::numeric_limits<double>::quiet_NaN());
    EXPECT_EQ(special, "inf,-inf,nan");
}
