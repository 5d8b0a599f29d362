// vmcs sweep: many missions over a parameter grid, in parallel, resumable, shardable.
#include "commands.hpp"

#include "vmcs/experiments/results_db.hpp"
#include "vmcs/experiments/sweep.hpp"
#include "vmcs/mapping/environment.hpp"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <iomanip>
#include <iostream>
#include <thread>

namespace vmcs::app {

Command addSweepCommand(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>("sweep.jsonl");
  auto opts = std::make_shared<experiments::SweepOptions>();
  auto shard = std::make_shared<std::string>("0/1");
  auto quiet = std::make_shared<bool>(false);
  auto db = std::make_shared<std::string>();
  auto list = std::make_shared<bool>(false);
  opts->threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  app.add_option("experiment", *file,
                 "Experiment YAML (base scenario, parameters, schemes, seeds), or a shipped experiment by name "
                 "(fig8, cluttered, ...)")
      ->required()
      ->transform(shippedFile(Shipped::Experiment));
  app.add_option("-o,--output", *out, "Results: one JSON line per run, appended as runs finish")->capture_default_str();
  app.add_option("-j,--threads", opts->threads, "Parallel runs (results do not depend on it)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  app.add_flag("--resume", opts->resume, "Continue an interrupted sweep: skip runs already in --output");
  app.add_option("--shard", *shard, "Run only shard I of N (I/N, 0-based): run r belongs to shard r mod N")
      ->capture_default_str();
  app.add_flag("-q,--quiet", *quiet, "No progress bar");
  auto dbAppend = std::make_shared<bool>(false);
  app.add_option("--db", *db,
                 "Also write all rows of --output to a new SQLite file in OMPL's benchmark-database layout "
                 "(Planner Arena; docs/sweeps.md)");
  app.add_flag("--db-append", *dbAppend, "--db may exist: add the runs it lacks (each run is stored once)");
  app.add_flag("--list", *list, "Print the runs (one JSON line each: run, scheme, seed, params) without running them");
  return [=]() -> int {
    return reportErrors("sweep", [&]() -> int {
      const auto slash = shard->find('/');
      try {
        if (slash == std::string::npos) throw std::invalid_argument("no slash");
        opts->shardIndex = std::stoi(shard->substr(0, slash));
        opts->shardCount = std::stoi(shard->substr(slash + 1));
      } catch (const std::exception&) {
        throw mapping::InputError("--shard: expected I/N with 0 <= I < N, got '" + *shard + "'");
      }
      if (opts->shardCount < 1 || opts->shardIndex < 0 || opts->shardIndex >= opts->shardCount)
        throw mapping::InputError("--shard: expected I/N with 0 <= I < N, got '" + *shard + "'");
      const auto e = experiments::loadExperiment(*file);
      if (*list) {
        for (const experiments::SweepRun& r : experiments::enumerateRuns(e)) {
          nlohmann::json params = nlohmann::json::object();
          for (const auto& [k, v] : r.params) params[k] = v;
          std::cout
              << nlohmann::json{{"run", r.index}, {"scheme", r.scheme}, {"seed", r.seed}, {"params", params}}.dump()
              << "\n";
        }
        return 0;
      }
      const auto dbMode = *dbAppend ? experiments::DbWrite::Append : experiments::DbWrite::New;
      if (*dbAppend && db->empty()) throw mapping::InputError("--db-append: expected --db FILE with it");
      if (!db->empty()) experiments::checkResultsDbTarget(*db, dbMode);  // before the sweep, not after it
      const auto total = experiments::enumerateRuns(e).size();
      if (!*quiet) {
        // A bar redrawn in place on a terminal; plain lines elsewhere (Slurm logs, files), at most
        // one per 10 s and one at the end, so a log holds no carriage returns.
        const bool tty = ::isatty(STDERR_FILENO) == 1;
        auto lastLine = std::make_shared<double>(-1e300);
        opts->progress = [tty, lastLine](long long done, long long all, double elapsed) {
          const double eta = done > 0 ? elapsed / static_cast<double>(done) * static_cast<double>(all - done) : 0.0;
          if (!tty) {
            if (done != all && elapsed - *lastLine < 10.0) return;
            *lastLine = elapsed;
            std::cerr << "vmcs sweep: " << done << "/" << all << " runs, " << std::fixed << std::setprecision(0)
                      << elapsed << " s, ETA " << eta << " s\n"
                      << std::defaultfloat << std::flush;
            return;
          }
          const int width = 30;
          const int filled = all > 0 ? static_cast<int>(width * done / all) : width;
          std::cerr << "\r  [" << std::string(static_cast<std::size_t>(filled), '#')
                    << std::string(static_cast<std::size_t>(width - filled), '.') << "] " << done << "/" << all << "  "
                    << std::fixed << std::setprecision(0) << elapsed << " s, ETA " << eta << " s   " << std::flush;
        };
        std::cerr << "vmcs sweep: " << e.name << ": " << total << " runs in all, shard " << *shard << ", "
                  << opts->threads << " threads -> " << *out << "\n";
      }
      const experiments::SweepReport report = experiments::runSweep(e, *out, *opts);
      if (!*quiet && ::isatty(STDERR_FILENO) == 1) std::cerr << "\n";  // end the bar's line
      std::cout << "vmcs sweep: " << report.ran << " runs done now";
      if (report.failed > 0) std::cout << " (" << report.failed << " failed)";
      std::cout << ", results in " << *out << "\n";
      if (!db->empty()) {
        experiments::writeResultsDb(experiments::readResultRows({*out}), *db, dbMode);
        std::cout << "vmcs sweep: database " << *db << " (OMPL benchmark layout)\n";
      }
      if (report.failed == 0) return 0;
      // The others finished; say which did not, and why the first did (each row holds its error).
      std::string which;
      for (std::size_t k = 0; k < report.failedRuns.size() && k < 10; ++k)
        which += (k ? ", " : "") + std::to_string(report.failedRuns[k]);
      if (report.failedRuns.size() > 10) which += ", ...";
      std::cerr << "vmcs sweep: " << report.failed << " of " << report.ran << " runs failed (run " << which
                << "); first: " << report.firstError << "; their rows in " << *out
                << " hold \"failed\": true and the error, and --resume runs them again\n";
      return 1;
    });
  };
}

Command addDbCommand(CLI::App& app) {
  auto parts = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  app.add_option("results", *parts, "JSON-lines result files of vmcs sweep (e.g. all shards)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("-o,--output", *out,
                 "New SQLite file to write (OMPL benchmark-database layout, for Planner Arena and "
                 "ompl_benchmark_statistics.py; docs/sweeps.md)")
      ->required();
  auto append = std::make_shared<bool>(false);
  app.add_flag("--append", *append,
               "--output may exist (a database vmcs db wrote): add the runs it lacks; each run "
               "(experiment, params, scheme, seed) is stored once");
  return [=]() -> int {
    return reportErrors("db", [&]() -> int {
      const auto rows = experiments::readResultRows(*parts);
      const std::size_t held =
          experiments::writeResultsDb(rows, *out, *append ? experiments::DbWrite::Append : experiments::DbWrite::New);
      std::cout << "vmcs db: " << rows.size() << " runs read; " << *out << " holds " << held << " runs\n";
      return 0;
    });
  };
}

}  // namespace vmcs::app
