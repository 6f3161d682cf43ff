#include "sinterdem/driver/run.hpp"

#include <omp.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "sinterdem/analysis/elastic_probe.hpp"
#include "sinterdem/core/error.hpp"
#include "sinterdem/core/interrupt.hpp"
#include "sinterdem/driver/checkpoint.hpp"
#include "sinterdem/driver/runner.hpp"
#include "sinterdem/generate/specimen.hpp"
#include "sinterdem/io/particle_file.hpp"
#include "sinterdem/output/run_folder.hpp"

namespace sdem {

// [output] elastic_probe: the stage it runs after, or an input error naming why it cannot run.
std::optional<std::size_t> checked_probe_stage(const Case& cs) {
    const auto fail = [&](const std::string& why) {
        throw InputError(input_error_message(cs.path, cs.line_of("output.elastic_probe"),
                                             "output.elastic_probe", why + "; set elastic_probe = false"));
    };
    if (const std::string why = elastic_probe_unsupported(cs); !why.empty()) fail(why);
    const std::optional<std::size_t> k = elastic_probe_stage(cs);
    if (!k) fail("no stage ends with the walls holding the specimen");
    return k;
}

int run_case(const Case& c, const RunOptions& options) {
    if (c.output.elastic_probe) checked_probe_stage(c);  // before a folder is claimed
    const int threads = options.threads.value_or(c.simulation.threads);
    if (threads > 0) omp_set_num_threads(threads);
    const std::uint64_t fingerprint = case_fingerprint(c);
    std::optional<Checkpoint> checkpoint;
    if (options.resume) {
        if (options.force)
            throw InputError("--force and --resume cannot be combined: --force discards the run in " +
                             options.out_dir + " that --resume would continue");
        const std::filesystem::path cp = std::filesystem::path(options.out_dir) / kCheckpointPath;
        std::error_code ec;
        // The advice must not send the user back here: a folder holding that run's files needs --force.
        if (!std::filesystem::exists(std::filesystem::symlink_status(cp, ec)) &&
            RunFolder::holds_results(options.out_dir))
            throw InputError(
                fmt::format("cannot resume: there is no checkpoint {} (the run in {} stopped before "
                            "writing one); start it afresh with --force instead of --resume, which "
                            "removes only the files that run wrote",
                            cp.string(), options.out_dir));
        checkpoint = read_checkpoint(cp);
        if (checkpoint->fingerprint != fingerprint)
            throw InputError(
                fmt::format("cannot resume the run in {}: its checkpoint was written for another case (the "
                            "resolved case or its "
                            "particles differ from {}); resume with the case file and --set options the run "
                            "was started with, or "
                            "start afresh with --force",
                            options.out_dir, c.path));
        if (checkpoint->program_version != SINTERDEM_VERSION && !options.quiet)
            fmt::print(
                stderr,
                "sinterdem: WARNING: the checkpoint was written by sinterdem {}, this is {}; the results may "
                "differ in the last bits from an uninterrupted run\n",
                checkpoint->program_version, SINTERDEM_VERSION);
    }
    // The inputs of a new run must survive it: the folder guard refuses to replace or delete them.
    std::vector<RunInput> inputs;
    if (!c.path.empty()) inputs.push_back({"the case file", c.path});
    if (!c.particles.file.empty()) inputs.push_back({"the particle file", c.particles.file});
    const InterruptScope interrupts;
    if (c.particles.generate && checkpoint) {
        // The run being resumed generated its specimen: build the simulation from specimen.csv as
        // it did; the checkpoint then supplies the state (including the placed punch).
        Case g = c;
        g.particles.file = std::filesystem::absolute(std::filesystem::path(options.out_dir) / "specimen.csv")
                               .lexically_normal()
                               .string();
        g.particles.records = read_particle_file(g.particles.file);
        RunFolder folder = RunFolder::prepare(options.out_dir, false, true);
        Runner runner(g, options, std::move(folder), Clock::now(), fingerprint, &*checkpoint);
        return runner.run();
    }
    if (c.particles.generate) {
        // Claim the folder first, so that a refused folder fails before a long generation; the
        // runner then takes over this claim and its lock.
        const auto start = Clock::now();
        RunFolder folder = RunFolder::prepare(options.out_dir, options.force, options.resume, inputs);
        GeneratedSpecimen g = generate_specimen(c, !options.quiet);
        g.updated_case.particles.file =
            std::filesystem::absolute(std::filesystem::path(options.out_dir) / "specimen.csv")
                .lexically_normal()
                .string();
        Runner runner(g.updated_case, options, std::move(folder), start, fingerprint, nullptr);
        runner.attach_specimen(g);
        return runner.run();
    }
    RunFolder folder = RunFolder::prepare(options.out_dir, options.force, options.resume, inputs);
    Runner runner(c, options, std::move(folder), Clock::now(), fingerprint,
                  checkpoint ? &*checkpoint : nullptr);
    return runner.run();
}

}  // namespace sdem
