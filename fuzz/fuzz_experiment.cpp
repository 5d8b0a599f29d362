// The experiment parser on arbitrary text, and the run listing of what it accepts.
#include "fuzz_common.hpp"
#include "vmcs/baselines/registry.hpp"
#include "vmcs/experiments/sweep.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool registered = [] {
    vmcs::baselines::registerSchemes();
    return true;
  }();
  (void)registered;
  try {
    // In a folder with nothing else: `base:` names files that do not exist.
    const auto e =
        vmcs::experiments::parseExperiment(vmcs::fuzz::text(data, size), (vmcs::fuzz::scratch() / "e.yaml").string());
    if (e.seeds <= 1000) (void)vmcs::experiments::enumerateRuns(e);
  } catch (const vmcs::mapping::InputError&) {}
  return 0;
}
