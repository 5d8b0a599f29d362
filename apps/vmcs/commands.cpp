#include "commands.hpp"

#include <csignal>

#include "vmcs/mapping/environment.hpp"
#include "vmcs/mapping/input_file.hpp"

#include <iostream>
#include <stdexcept>

namespace vmcs::app {

namespace {
volatile std::sig_atomic_t gStopSignal = 0;
extern "C" void recordStopSignal(int signal) { gStopSignal = signal; }
}  // namespace

Interrupted::Interrupted(int signal)
    : std::runtime_error(std::string("interrupted by ") + (signal == SIGINT ? "SIGINT" : "SIGTERM") +
                         "; nothing was written"),
      signal_(signal) {}

void catchStopSignals() {
  struct sigaction sa {};
  sa.sa_handler = recordStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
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

std::string readTokenFile(const std::string& path) {
  std::string t = mapping::readInputFile(path, 4096, "a file holding a bearer token");
  while (!t.empty() && (t.back() == '\n' || t.back() == '\r' || t.back() == ' ')) t.pop_back();
  if (t.empty() || t.find_first_of(" \t\r\n") != std::string::npos)
    throw mapping::InputError(path + ": expected one token (no spaces) on one line");
  return t;
}

}  // namespace vmcs::app
