#pragma once
// The vmcs subcommands. Each registers its options on the CLI11 app and returns the
// function that runs it (exit status: 0 ok, 1 run failed, 2 bad input).

#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace vmcs::app {

using Command = std::function<int()>;

Command addRunCommand(CLI::App& app);
Command addScenarioCommand(CLI::App& app);
Command addBenchCommand(CLI::App& app);
Command addMapCommand(CLI::App& app);
Command addPlanCommand(CLI::App& app);
Command addSweepCommand(CLI::App& app);
Command addDbCommand(CLI::App& app);
Command addRenderCommand(CLI::App& app);
Command addReplayCommand(CLI::App& app);
Command addServeCommand(CLI::App& app);

/// Exit status for bad input (a wrong flag, file or value).
inline constexpr int kExitBadInput = 2;

/// Thrown when SIGINT or SIGTERM asked a command to stop; reportErrors() turns it into
/// exit status 128 + signal (130, 143) after the stack has unwound (staging folders removed).
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal);
  [[nodiscard]] int signal() const { return signal_; }

 private:
  int signal_;
};

/// Installs SIGINT and SIGTERM handlers that only record the signal; stopRequested()
/// then returns it (0 = none). For long commands that can stop between steps.
void catchStopSignals();
[[nodiscard]] int stopRequested();

/// Runs a subcommand's @p body and turns what it throws into the exit status: bad input
/// (mapping::InputError, std::invalid_argument) prints "vmcs NAME: error: ..." and gives 2,
/// any other failure prints "vmcs NAME: failed: ..." and gives 1.
int reportErrors(const char* name, const std::function<int()>& body);

/// The shipped data (maps, example scenarios and experiments, render and replay files):
/// $VMCS_DATA_DIR if set, else share/vmcs beside the executable's bin/ (the build tree
/// mirrors the install tree, so both find it the same way).
[[nodiscard]] std::filesystem::path dataDir();

/// What a shipped name stands for, and where under dataDir() it is looked up.
enum class Shipped {
  Map,         ///< maps/NAME.bt, maps/NAME.ot
  Scenario,    ///< maps/NAME.yaml (a map's scenario), examples/scenarios/NAME.yaml
  Experiment,  ///< examples/experiments/NAME.yaml
};

/// @p arg itself when it is a path that exists, or has a folder or an extension (so that a
/// missing file is reported by the reader under the name the user gave); otherwise the
/// shipped file of that name ("forest" -> dataDir()/maps/forest.bt). Throws
/// mapping::InputError naming the shipped names when there is none.
[[nodiscard]] std::string resolveShipped(const std::string& arg, Shipped kind);
/// A CLI11 transform for a file argument that may also be a shipped name: replaces the
/// value by resolveShipped()'s path; the error otherwise says what would work.
[[nodiscard]] CLI::Validator shippedFile(Shipped kind);
/// The names resolveShipped() accepts for @p kind, sorted.
[[nodiscard]] std::vector<std::string> shippedNames(Shipped kind);

/// The bearer token in @p path (`serve` and `bench --service` --token-file): one token, no
/// spaces, on one line; throws mapping::InputError naming the file otherwise.
[[nodiscard]] std::string readTokenFile(const std::string& path);

}  // namespace vmcs::app
