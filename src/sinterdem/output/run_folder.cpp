#include "sinterdem/output/run_folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "sinterdem/core/error.hpp"
#include "sinterdem/output/atomic_file.hpp"

#ifndef SINTERDEM_VERSION
#define SINTERDEM_VERSION "unknown"
#endif

namespace sdem {

namespace fs = std::filesystem;

namespace {

// Names that only a sinterdem run writes; any of them marks a folder as another run's results.
// specimen.csv/.vtu are written by generated runs and by `generate`.
constexpr const char* kResultNames[] = {"history.csv", "summary.json", "track.csv",    "case.toml",
                                        "snapshots",   "checkpoint",   "specimen.csv", "specimen.vtu"};

// A manifest entry is usable only if it stays inside DIR: a damaged or hand-edited manifest
// must never make --force delete anything outside the folder.
std::optional<fs::path> safe_relative(const fs::path& p) {
    if (p.empty() || p.is_absolute() || p.has_root_name() || p.has_root_directory()) return std::nullopt;
    fs::path norm = p.lexically_normal();
    if (norm.empty() || norm == ".") return std::nullopt;
    for (const auto& part : norm) {
        if (part == "..") return std::nullopt;
    }
    return norm;
}

// The listed files, or nullopt if the manifest is not a readable sinterdem manifest.
std::optional<std::vector<std::string>> read_manifest(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) return std::nullopt;
    std::stringstream buf;
    buf << in.rdbuf();
    nlohmann::json j = nlohmann::json::parse(buf.str(), nullptr, false);
    if (j.is_discarded() || !j.is_object() || j.value("program", "") != "sinterdem" || !j.contains("files") ||
        !j["files"].is_array()) {
        return std::nullopt;
    }
    std::vector<std::string> files;
    for (const auto& f : j["files"]) {
        if (!f.is_string()) return std::nullopt;
        files.push_back(f.get<std::string>());
    }
    return files;
}

// Removes the folders between FILE and DIR that are empty now (snapshots/<stage>/ ...).
// fs::remove on a folder fails unless it is empty, so nothing with content is ever touched.
void remove_empty_parents(const fs::path& dir, fs::path rel) {
    for (rel = rel.parent_path(); !rel.empty(); rel = rel.parent_path()) {
        std::error_code ec;
        const fs::path p = dir / rel;
        if (!fs::is_directory(fs::symlink_status(p, ec)) || !fs::is_empty(p, ec) || ec) return;
        if (!fs::remove(p, ec)) return;
    }
}

// Removes what a write_file_atomically of DIR/REL left behind when the process died before the
// rename: ".<name>.tmp.<pid>" next to it. Only that exact pattern, so nothing else is touched.
void remove_stale_temporaries(const fs::path& dir, const fs::path& rel) {
    const fs::path folder = (dir / rel).parent_path();
    std::string prefix(1, '.');  // appended piecewise: GCC 12 warns (-Wrestrict) on "." + s + "..."
    prefix += rel.filename().string();
    prefix += ".tmp.";
    std::error_code ec;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
        if (name.find_first_not_of("0123456789", prefix.size()) != std::string::npos) continue;
        std::error_code rm;
        if (fs::is_regular_file(it->symlink_status(rm))) fs::remove(it->path(), rm);
    }
}

// INPUT relative to DIR if it lies inside DIR (symbolic links resolved), else nullopt.
std::optional<fs::path> inside(const fs::path& dir, const fs::path& input) {
    std::error_code ec;
    const fs::path d = fs::weakly_canonical(fs::absolute(dir, ec), ec);
    if (ec) return std::nullopt;
    const fs::path f = fs::weakly_canonical(fs::absolute(input, ec), ec);
    if (ec) return std::nullopt;
    const fs::path rel = f.lexically_relative(d);
    if (rel.empty() || rel == "." || *rel.begin() == "..") return std::nullopt;
    return rel;
}

bool is_result_name(const fs::path& rel) {
    const std::string first = rel.begin()->string();
    for (const char* name : kResultNames)
        if (first == name) return true;
    return false;
}

}  // namespace

std::optional<FolderLock> FolderLock::try_lock(const fs::path& dir) {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
        throw InputError(fmt::format("cannot open the folder {}: {}", dir.string(), std::strerror(errno)));
    int rc;
    do {
        rc = ::flock(fd, LOCK_EX | LOCK_NB);
    } while (rc != 0 && errno == EINTR);
    if (rc != 0) {
        const int err = errno;
        ::close(fd);
        if (err == EWOULDBLOCK) return std::nullopt;
        // A file system without flock support: the folder guard alone protects it.
        if (err != ENOLCK && err != EINVAL && err != ENOTSUP)
            throw InputError(fmt::format("cannot lock the folder {}: {}", dir.string(), std::strerror(err)));
        return FolderLock(-1);
    }
    return FolderLock(fd);
}

FolderLock& FolderLock::operator=(FolderLock&& other) noexcept {
    if (this != &other) {
        if (fd_ >= 0) ::close(fd_);
        fd_ = std::exchange(other.fd_, -1);
    }
    return *this;
}

FolderLock::~FolderLock() {
    if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
}

bool RunFolder::holds_results(const fs::path& dir) {
    std::error_code ec;
    for (const char* name : kResultNames)
        if (fs::exists(fs::symlink_status(dir / name, ec))) return true;
    const fs::path manifest = dir / kManifestName;
    if (!fs::exists(fs::symlink_status(manifest, ec))) return false;
    const auto listed = read_manifest(manifest);
    return !listed || !listed->empty();
}

RunFolder RunFolder::prepare(const fs::path& dir, bool force, bool resume,
                             const std::vector<RunInput>& inputs) {
    const std::string shown = dir.string();
    if (force && resume) {
        throw InputError("--force and --resume cannot be combined: --force discards the run in " + shown +
                         " that --resume would continue");
    }
    std::error_code ec;
    const fs::file_status st = fs::status(dir, ec);
    if (fs::exists(st)) {
        if (!fs::is_directory(st)) throw InputError(fmt::format("{} exists and is not a folder", shown));
    } else {
        fs::create_directories(dir, ec);
        if (ec) throw InputError(fmt::format("cannot create the output folder {}: {}", shown, ec.message()));
    }

    // Everything below, the checks as well as the writes, happens under the folder's lock, so two
    // processes started at the same moment cannot both find the folder free.
    std::optional<FolderLock> lock = FolderLock::try_lock(dir);
    if (!lock)
        throw InputError(
            fmt::format("{} is in use: another sinterdem process (a run, generate, sweep or report) is "
                        "writing into it now; wait until it has ended, or choose another output folder",
                        shown));
    if (::access(dir.c_str(), W_OK | X_OK) != 0)
        throw InputError(
            fmt::format("cannot write into the output folder {}: {}", shown, std::strerror(errno)));

    RunFolder folder(dir, std::move(*lock));
    const fs::path manifest = dir / kManifestName;
    const bool has_manifest = fs::exists(fs::symlink_status(manifest, ec));
    std::optional<std::vector<std::string>> listed;
    if (has_manifest) listed = read_manifest(manifest);

    // The run's own inputs are never replaced by its outputs nor deleted by --force.
    if (!resume) {
        for (const RunInput& input : inputs) {
            const auto rel = inside(dir, input.path);
            if (!rel) continue;
            const std::string name = rel->generic_string();
            const bool listed_here =
                listed && std::find(listed->begin(), listed->end(), name) != listed->end();
            if (!is_result_name(*rel) && !(force && listed_here)) continue;
            const std::string why = force && listed_here
                                        ? "the earlier run there wrote it, so --force would delete it"
                                        : "under a name of the results a run writes there";
            throw InputError(
                fmt::format("{} {} is in the output folder {}, {}; keep the inputs outside the output "
                            "folder, or choose another output folder (e.g. --out {})",
                            input.what, input.path.string(), shown, why, (dir / "run").string()));
        }
    }

    if (holds_results(dir) && !force && !resume) {
        throw InputError(fmt::format(
            "{} holds the results of another run; pass --force to overwrite them or --resume to continue it",
            shown));
    }
    if (resume && has_manifest && !listed) {
        throw InputError(
            fmt::format("{} is not a valid sinterdem run manifest, so the run in {} cannot be resumed",
                        manifest.string(), shown));
    }

    // Temporaries of atomic writes cut short by a kill are ours; neither --force nor --resume
    // should leave them around.
    if ((force || resume) && listed) {
        remove_stale_temporaries(dir, kManifestName);
        for (const std::string& entry : *listed)
            if (const auto rel = safe_relative(entry)) remove_stale_temporaries(dir, *rel);
    }

    if (force && listed) {
        for (const std::string& entry : *listed) {
            const auto rel = safe_relative(entry);
            if (!rel) continue;
            const fs::path p = dir / *rel;
            // Only plain files and links are ours to delete; a folder under a listed name is not.
            const fs::file_status ls = fs::symlink_status(p, ec);
            if (ec || !fs::exists(ls) || fs::is_directory(ls)) continue;
            if (!fs::remove(p, ec) || ec) {
                throw RuntimeFailure(fmt::format("cannot remove {} of the previous run: {}", p.string(),
                                                 ec ? ec.message() : "unknown error"));
            }
            remove_empty_parents(dir, *rel);
        }
    } else if (resume && listed) {
        for (const std::string& entry : *listed) {
            if (const auto rel = safe_relative(entry);
                rel && folder.known_.insert(rel->generic_string()).second) {
                folder.files_.push_back(rel->generic_string());
            }
        }
    }

    // Claim the folder at once so that even a run that dies before its first output is recognised.
    if (!(resume && listed)) {
        try {
            folder.write_manifest();
        } catch (const RuntimeFailure& e) {
            throw InputError(fmt::format("cannot write into the output folder {} ({})", shown, e.what()));
        }
    }
    return folder;
}

void RunFolder::record(const fs::path& relative) {
    const auto rel = safe_relative(relative);
    if (!rel) {
        throw std::invalid_argument("RunFolder::record needs a path inside the run folder, got '" +
                                    relative.string() + "'");
    }
    if (!known_.insert(rel->generic_string()).second) return;
    files_.push_back(rel->generic_string());
    write_manifest();
}

void RunFolder::write_manifest() const {
    nlohmann::json j;
    j["program"] = "sinterdem";
    j["version"] = SINTERDEM_VERSION;
    j["files"] = files_;
    write_file_atomically(dir_ / kManifestName, j.dump(2) + "\n");
}

}  // namespace sdem
