#include "commands.hpp"

#include <csignal>

#include "vmcs/mapping/environment.hpp"
#include "vmcs/mapping/input_file.hpp"

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <set>
#include <stdexcept>
#include <system_error>

namespace vmcs::app {

namespace {
volatile std::sig_atomic_t gStopSignal = 0;
extern "C" void recordStopSignal(int signal) { gStopSignal = signal; }
}  // namespace

Interrupted::Interrupted(int signal)
    : std::runtime_error(std::string("interrupted by ") +
                         (signal == SIGINT   ? "SIGINT"
                          : signal == SIGHUP ? "SIGHUP"
                                             : "SIGTERM") +
                         "; nothing was written"),
      signal_(signal) {}

void catchStopSignals() {
  struct sigaction sa {};
  sa.sa_handler = recordStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGHUP, &sa, nullptr);  // a closed terminal stops a run as cleanly as Ctrl-C
}

int stopRequested() { return static_cast<int>(gStopSignal); }

int reportErrors(const char* name, const std::function<int()>& body) {
  try {
    return body();
  } catch (const Interrupted& e) {  // the stack has unwound: staging folders are gone
    std::cerr << "vmcs " << name << ": " << e.what() << "\n";
    return 128 + e.signal();
  } catch (const mapping::InputError& e) {  // a scenario, map, recording or output folder
    std::cerr << "vmcs " << name << ": error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {  // a value out of range
    std::cerr << "vmcs " << name << ": error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "vmcs " << name << ": failed: " << e.what() << "\n";
    return 1;
  }
}

namespace fs = std::filesystem;

fs::path dataDir() {
  if (const char* d = std::getenv("VMCS_DATA_DIR"); d != nullptr && *d != '\0') return d;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return exe.parent_path().parent_path() / "share" / "vmcs";
}

namespace {
struct Place {
  const char* folder;
  std::vector<const char*> extensions;
};

std::vector<Place> placesOf(Shipped kind) {
  switch (kind) {
    case Shipped::Map:
      return {{"maps", {".bt", ".ot"}}};
    case Shipped::Scenario:
      return {{"maps", {".yaml"}}, {"examples/scenarios", {".yaml"}}};
    case Shipped::Experiment:
      return {{"examples/experiments", {".yaml"}}};
  }
  return {};
}

const char* kindName(Shipped kind) {
  switch (kind) {
    case Shipped::Map:
      return "map";
    case Shipped::Scenario:
      return "scenario";
    case Shipped::Experiment:
      return "experiment";
  }
  return "file";
}
}  // namespace

std::vector<std::string> shippedNames(Shipped kind) {
  std::set<std::string> names;
  const fs::path root = dataDir();
  for (const Place& place : placesOf(kind)) {
    std::error_code ec;
    for (fs::directory_iterator it(root / place.folder, ec), end; !ec && it != end; it.increment(ec)) {
      const fs::path& f = it->path();
      for (const char* ext : place.extensions)
        if (f.extension() == ext && it->is_regular_file(ec)) names.insert(f.stem().string());
    }
  }
  return {names.begin(), names.end()};
}

std::string resolveShipped(const std::string& arg, Shipped kind) {
  std::error_code ec;
  const fs::path given(arg);
  // A folder of that name (say a run's output, `vmcs run boxes -o boxes`) does not hide the
  // shipped file; any other file does.
  if (arg.empty() || given.has_parent_path() || given.has_extension() ||
      (fs::exists(given, ec) && !fs::is_directory(given, ec)))
    return arg;
  const fs::path root = dataDir();
  for (const Place& place : placesOf(kind)) {
    for (const char* ext : place.extensions) {
      const fs::path f = root / place.folder / (arg + ext);
      if (fs::is_regular_file(f, ec)) return f.string();
    }
  }
  const std::vector<std::string> names = shippedNames(kind);
  std::string msg = arg + ": no such file, and no shipped " + kindName(kind) + " of that name (";
  if (names.empty()) {
    msg += "none found in ";
    msg += root.string();
    msg += "; set VMCS_DATA_DIR";
  } else {
    msg += "shipped: ";
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (i > 0) msg += ", ";
      msg += names[i];
    }
  }
  throw mapping::InputError(msg + ")");
}

CLI::Validator shippedFile(Shipped kind) {
  return {[kind](std::string& value) -> std::string {
            try {
              value = resolveShipped(value, kind);
            } catch (const std::exception& e) {
              return e.what();
            }
            std::error_code ec;
            if (!fs::exists(value, ec)) return value + ": no such file";
            return {};  // a folder, FIFO or device: the reader says it is not a regular file
          },
          std::string("FILE|") + (kind == Shipped::Map        ? "MAP"
                                  : kind == Shipped::Scenario ? "SCENARIO"
                                                              : "EXPERIMENT")};
}

std::string readTokenFile(const std::string& path) {
  std::string t = mapping::readInputFile(path, 4096, "a file holding a bearer token");
  while (!t.empty() && (t.back() == '\n' || t.back() == '\r' || t.back() == ' ')) t.pop_back();
  if (t.empty() || t.find_first_of(" \t\r\n") != std::string::npos)
    throw mapping::InputError(path + ": expected one token (no spaces) on one line");
  return t;
}

}  // namespace vmcs::app
