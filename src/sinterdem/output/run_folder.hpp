// The output folder guard of the public interface (docs/interface.md §2): `run` refuses a folder that holds
// the results of another run unless --force or --resume, and --force deletes only files that
// sinterdem itself wrote there. What was written is kept in a manifest, ".sinterdem-run.json".
#pragma once

#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace sdem {

// An exclusive, non-blocking flock(2) on a folder, released when the object is destroyed (or
// the process ends). The descriptor is close-on-exec, so a child (the report script) does not
// keep it past the parent. Move-only.
class FolderLock {
  public:
    // The lock of DIR (an existing folder), or an empty optional if another process holds it.
    // Throws InputError if DIR cannot be opened.
    static std::optional<FolderLock> try_lock(const std::filesystem::path& dir);

    FolderLock(FolderLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
    FolderLock& operator=(FolderLock&& other) noexcept;
    FolderLock(const FolderLock&) = delete;
    FolderLock& operator=(const FolderLock&) = delete;
    ~FolderLock();

  private:
    explicit FolderLock(int fd) : fd_(fd) {}
    int fd_ = -1;
};

// An input file of the run being started (its case file, its particle file), which the folder
// guard must never delete or replace.
struct RunInput {
    std::string what;  // "the case file", "the particle file"
    std::filesystem::path path;
};

class RunFolder {
  public:
    static constexpr const char* kManifestName = ".sinterdem-run.json";

    // Creates DIR if missing and claims it for this run.
    // - A folder another sinterdem process is writing into (it holds the folder's lock) is
    //   refused with InputError, whatever FORCE and RESUME say.
    // - A folder that cannot be written into is refused with InputError naming it.
    // - Unless RESUME, an input of INPUTS inside DIR that this run would replace (a name of
    //   holds_results' list) or that FORCE would delete (listed in the manifest) is refused with
    //   InputError naming the file.
    // - A folder holding results of another run (holds_results) is refused with InputError
    //   unless FORCE or RESUME.
    // - FORCE: the files listed in the existing manifest are deleted (and folders that become
    //   empty through that); nothing else is touched. The manifest starts afresh.
    // - RESUME: the manifest's file list is kept and extended.
    // - FORCE or RESUME: temporaries that interrupted atomic writes of listed files left behind
    //   (".<file>.tmp.<pid>") are removed.
    // FORCE together with RESUME is an InputError.
    static RunFolder prepare(const std::filesystem::path& dir, bool force, bool resume,
                             const std::vector<RunInput>& inputs = {});

    // Whether DIR holds results of a run: a manifest listing at least one file (or one that is
    // not readable as ours), or any of history.csv, summary.json, track.csv, case.toml,
    // specimen.csv, specimen.vtu, snapshots/, checkpoint/. A manifest with an empty list, left
    // by a start that was refused or killed before its first output, is no result.
    static bool holds_results(const std::filesystem::path& dir);

    // DIR / relative.
    std::filesystem::path path(const std::string& relative) const { return dir_ / relative; }
    const std::filesystem::path& dir() const { return dir_; }

    // Adds a file (relative to DIR, without "..") to the manifest and rewrites the manifest
    // atomically. Call it when the file is first created, before or right after writing it, so a
    // crash in between cannot leave an unlisted file behind. Recording twice is harmless.
    void record(const std::filesystem::path& relative);

    // The recorded files in recording order.
    const std::vector<std::string>& files() const { return files_; }

  private:
    RunFolder(std::filesystem::path dir, FolderLock lock) : dir_(std::move(dir)), lock_(std::move(lock)) {}
    void write_manifest() const;

    std::filesystem::path dir_;
    FolderLock lock_;
    std::vector<std::string> files_;
    std::set<std::string> known_;
};

}  // namespace sdem
