// The output folder guard of the public interface (spec §2): `run` refuses a folder that holds
// the results of another run unless --force or --resume, and --force deletes only files that
// sinterdem itself wrote there. What was written is kept in a manifest, ".sinterdem-run.json".
#pragma once

#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace sdem {

class RunFolder {
  public:
    static constexpr const char* kManifestName = ".sinterdem-run.json";

    // Creates DIR if missing and claims it for this run.
    // - A folder holding results of another run (a manifest, or any of history.csv,
    //   summary.json, track.csv, case.toml, snapshots/, checkpoint/) is refused with InputError
    //   unless FORCE or RESUME.
    // - FORCE: the files listed in the existing manifest are deleted (and folders that become
    //   empty through that); nothing else is touched. The manifest starts afresh.
    // - RESUME: the manifest's file list is kept and extended.
    // - FORCE or RESUME: temporaries that interrupted atomic writes of listed files left behind
    //   (".<file>.tmp.<pid>") are removed.
    // FORCE together with RESUME is an InputError.
    static RunFolder prepare(const std::filesystem::path& dir, bool force, bool resume);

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
    explicit RunFolder(std::filesystem::path dir) : dir_(std::move(dir)) {}
    void write_manifest() const;

    std::filesystem::path dir_;
    std::vector<std::string> files_;
    std::set<std::string> known_;
};

}  // namespace sdem
