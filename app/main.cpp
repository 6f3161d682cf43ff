// sinterdem command line (docs/interface.md §2): run, check, generate, report, sweep, calibrate, schema,
// --version.
#include <climits>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <omp.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "sinterdem/core/error.hpp"
#include "sinterdem/core/interrupt.hpp"
#include "sinterdem/driver/case_check.hpp"
#include "sinterdem/driver/run.hpp"
#include "sinterdem/generate/specimen.hpp"
#include "sinterdem/io/case_reader.hpp"
#include "sinterdem/io/case_schema.hpp"
#include "sinterdem/io/case_writer.hpp"
#include "sinterdem/output/atomic_file.hpp"
#include "sinterdem/output/run_folder.hpp"
#include "sinterdem/simd/isa.hpp"
#include "sinterdem/study/calibrate.hpp"
#include "sinterdem/study/report_tool.hpp"
#include "sinterdem/study/sweep.hpp"

namespace {

using Overrides = std::vector<std::string>;

int run_command(const std::string& case_path, const Overrides& overrides, const sdem::RunOptions& options) {
    const sdem::Case c = sdem::read_case(case_path, overrides);
    return sdem::run_case(c, options);
}

int check_command(const std::string& case_path, const Overrides& overrides) {
    const sdem::Case c = sdem::read_case(case_path, overrides);
    const sdem::CaseCheck r = sdem::check_case(c);
    fmt::print("{}", r.resolved_toml);
    for (const std::string& w : r.warnings) fmt::print(stderr, "sinterdem: WARNING: {}\n", w);
    fmt::print(stderr, "{}: valid case ({} materials, {} particles, {} walls, {} stages)\n", case_path,
               r.materials, r.particles, r.walls, r.stages);
    return sdem::kExitOk;
}

// Builds the specimen only: specimen.csv/.vtu, summary.json with its quality, and case.toml, the
// case resolved to run it from specimen.csv (upper punch at the packed height).
int generate_command(const std::string& case_path, const Overrides& overrides, const std::string& out_dir,
                     int threads, bool force, bool quiet) {
    sdem::Case c = sdem::read_case(case_path, overrides);
    if (!c.particles.generate)
        throw sdem::InputError(
            sdem::input_error_message(case_path, c.line_of("particles.file"), "particles",
                                      "the case has no [particles.generate] table to build"));
    const int n = threads >= 0 ? threads : c.simulation.threads;
    if (n > 0) omp_set_num_threads(n);
    sdem::RunFolder folder = sdem::RunFolder::prepare(out_dir, force, false, {{"the case file", case_path}});
    const sdem::InterruptScope interrupts;  // the generation polls it (Ctrl-C answered at once)
    sdem::GeneratedSpecimen g = sdem::generate_specimen(c, !quiet);
    sdem::write_specimen_files(folder, g.particles, g.updated_case);
    g.updated_case.particles.file =
        std::filesystem::absolute(folder.path("specimen.csv")).lexically_normal().string();
    folder.record("case.toml");
    sdem::write_file_atomically(folder.path("case.toml"), sdem::case_to_toml(g.updated_case));
    nlohmann::json summary;
    summary["specimen"] = g.quality;
    folder.record("summary.json");
    sdem::write_file_atomically(folder.path("summary.json"), summary.dump(2) + "\n");
    if (!quiet)
        fmt::print(stderr, "sinterdem: specimen of {} particles in {}\n", g.particles.size(), out_dir);
    return sdem::kExitOk;
}

// --set KEY=VALUE, repeatable; one value per occurrence so that it never swallows the case path.
void add_set_option(CLI::App* sub, Overrides& overrides) {
    sub->add_option("--set", overrides,
                    "override a case key before validation, KEY=VALUE with VALUE in TOML (repeatable), e.g. "
                    "--set stage.sintering.temperature=1573")
        ->expected(1)
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
        ->type_name("KEY=VALUE");
}

// --threads N: a whole number >= 0, said so in words (CLI11's NonNegativeNumber prints its range
// as a 300-digit number and calls a word "not in range").
CLI::Validator thread_count() {
    return CLI::Validator(
        [](std::string& text) -> std::string {
            std::size_t used = 0;
            long long n = -1;
            try {
                n = std::stoll(text, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used == 0 || used != text.size() || n < 0 || n > INT_MAX)
                return fmt::format("expected a whole number of threads >= 0 (0: all cores), got '{}'", text);
            return {};
        },
        "N>=0");
}

}  // namespace

int main(int argc, char** argv) {
    // A file-size limit (ulimit -f) then makes a write fail with EFBIG instead of killing the
    // process: the write error is reported and the last good checkpoint kept, as on a full disk.
    std::signal(SIGXFSZ, SIG_IGN);
    CLI::App app{"sinterdem: discrete element simulation of pressure-assisted sintering"};
    app.require_subcommand(0, 1);
    bool show_version = false;
    app.add_flag("--version", show_version, "print the version and exit");

    std::string case_path, out_dir;
    sdem::RunOptions run_options;
    int threads = -1;
    auto* run = app.add_subcommand("run", "run a case");
    run->add_option("case", case_path, "case file (TOML)")->required();
    run->add_option("--out", out_dir, "output folder")->required();
    run->add_option("--threads", threads, "number of threads (0: all cores)")->check(thread_count());
    run->add_flag("--force", run_options.force, "overwrite the results of another run in the output folder");
    run->add_flag("--resume", run_options.resume,
                  "continue the run in the output folder from its checkpoint");
    run->add_flag("--quiet", run_options.quiet, "no progress lines");
    Overrides run_set, check_set, gen_set;
    add_set_option(run, run_set);

    auto* check = app.add_subcommand("check", "parse and validate a case; print the resolved case");
    check->add_option("case", case_path, "case file (TOML)")->required();
    add_set_option(check, check_set);

    std::string gen_case, gen_out;
    int gen_threads = -1;
    bool gen_force = false, gen_quiet = false;
    auto* generate = app.add_subcommand("generate", "build the specimen of [particles.generate] only");
    generate->add_option("case", gen_case, "case file (TOML)")->required();
    generate->add_option("--out", gen_out, "output folder")->required();
    generate->add_option("--threads", gen_threads, "number of threads (0: all cores)")->check(thread_count());
    generate->add_flag("--force", gen_force, "overwrite the results of another run in the output folder");
    generate->add_flag("--quiet", gen_quiet, "no progress lines");
    add_set_option(generate, gen_set);

    std::string report_dir;
    auto* report = app.add_subcommand("report", "plots (PNG) and report.md from a finished or partial run");
    report->add_option("dir", report_dir, "output folder of a run")->required();

    sdem::SweepOptions sweep_options;
    int sweep_threads = -1;
    auto* sweep =
        app.add_subcommand("sweep", "run a case once per value of one key; tabulate and plot the results");
    sweep->add_option("case", sweep_options.case_path, "case file (TOML)")->required();
    sweep->add_option("--out", sweep_options.out_dir, "output folder of the sweep")->required();
    sweep
        ->add_option("--vary", sweep_options.vary,
                     "the key and its values, e.g. stage.sintering.temperature=1573,1673")
        ->required()
        ->type_name("KEY=V1,V2,...");
    sweep->add_option("--threads", sweep_threads, "number of threads (0: all cores)")->check(thread_count());
    sweep->add_flag("--force", sweep_options.force,
                    "overwrite the results of an earlier sweep in the output folder");
    sweep->add_flag(
        "--resume", sweep_options.resume,
        "continue an interrupted sweep: keep its finished runs, resume the interrupted one, run the rest");
    sweep->add_flag("--quiet", sweep_options.quiet, "no progress lines");
    add_set_option(sweep, sweep_options.overrides);

    sdem::CalibrateOptions calib_options;
    int calib_threads = -1, calib_budget = -1, calib_jobs = -1;
    auto* calibrate =
        app.add_subcommand("calibrate", "fit case keys to measured targets (docs/calibration.md)");
    calibrate->add_option("case", calib_options.case_path, "case file (TOML)")->required();
    calibrate->add_option("--spec", calib_options.spec_path, "calibration spec (TOML)")->required();
    calibrate->add_option("--out", calib_options.out_dir, "output folder of the calibration")->required();
    calibrate->add_option("--threads", calib_threads, "number of threads of each run (0: all cores)")
        ->check(thread_count());
    calibrate
        ->add_option("--budget", calib_budget, "most runs of the optimizer (overrides [optimizer].budget)")
        ->check(CLI::PositiveNumber);
    calibrate
        ->add_option("--jobs", calib_jobs,
                     "runs at once, each in its own process, where the points are known ahead (default: "
                     "cores / threads of each run, at least 1); the results do not depend on it")
        ->check(CLI::PositiveNumber);
    auto* calib_force = calibrate->add_flag("--force", calib_options.force,
                                            "overwrite an earlier calibration in the output folder");
    calibrate->add_flag("--resume", calib_options.resume, "continue the calibration in the output folder")
        ->excludes(calib_force);
    calibrate->add_flag("--quiet", calib_options.quiet, "no progress lines");

    bool schema_markdown = false;
    auto* schema =
        app.add_subcommand("schema", "print the case-file reference generated from the case schema");
    schema->add_flag("--markdown", schema_markdown, "as Markdown: the text of docs/case-reference.md")
        ->required();

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? sdem::kExitOk : sdem::kExitInput;
    }
    // SINTERDEM_ISA (src/sinterdem/simd/README.md) names a lower path for the vector kernels.
    if (const std::string& isa_error = sdem::simd::isa_request_error(); !isa_error.empty()) {
        fmt::print(stderr, "sinterdem: {}\n", isa_error);
        return sdem::kExitInput;
    }
    if (show_version) {
        fmt::print("sinterdem {}\n", SINTERDEM_VERSION);
        std::string isas;
        for (const sdem::simd::Isa isa : sdem::simd::supported_isas())
            isas += (isas.empty() ? "" : " ") + std::string(sdem::simd::isa_name(isa));
        fmt::print("instruction sets: {} (in use: {})\n", isas,
                   sdem::simd::isa_name(sdem::simd::active_isa()));
        return sdem::kExitOk;
    }
    try {
        if (*run) {
            run_options.out_dir = out_dir;
            if (threads >= 0) run_options.threads = threads;
            return run_command(case_path, run_set, run_options);
        }
        if (*check) return check_command(case_path, check_set);
        if (*schema) {
            fmt::print("{}", sdem::schema::case_reference_markdown());
            return sdem::kExitOk;
        }
        if (*generate) return generate_command(gen_case, gen_set, gen_out, gen_threads, gen_force, gen_quiet);
        if (*report) return sdem::report_command(report_dir);
        if (*sweep) {
            if (sweep_threads >= 0) sweep_options.threads = sweep_threads;
            return sdem::run_sweep(sweep_options);
        }
        if (*calibrate) {
            if (calib_threads >= 0) calib_options.threads = calib_threads;
            if (calib_budget > 0) calib_options.budget = calib_budget;
            if (calib_jobs > 0) calib_options.jobs = calib_jobs;
            return sdem::run_calibration(calib_options);
        }
        fmt::print(stderr, "{}", app.help());
        return sdem::kExitInput;
    } catch (const sdem::InputError& e) {
        fmt::print(stderr, "sinterdem: {}\n", e.what());
        return sdem::kExitInput;
    } catch (const sdem::RuntimeFailure& e) {
        fmt::print(stderr, "sinterdem: the simulation failed: {}\n", e.what());
        return sdem::kExitRuntime;
    } catch (const sdem::Interrupted& e) {
        fmt::print(stderr,
                   "sinterdem: {}; no step had been simulated, so there is no checkpoint: start the command "
                   "again\n",
                   e.what());
        return sdem::interrupt_exit_code(e.signal());
    } catch (const std::exception& e) {
        fmt::print(stderr, "sinterdem: {}\n", e.what());
        return sdem::kExitRuntime;
    }
}
