// The scenario parser and validation on arbitrary text; an accepted scenario must write
// out and read back to the same text (a written scenario always reruns).
#include "fuzz_common.hpp"
#include "vmcs/baselines/registry.hpp"
#include "vmcs/swarm/scenario_io.hpp"

#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool registered = [] {
    vmcs::baselines::registerSchemes();
    return true;
  }();
  (void)registered;
  vmcs::swarm::Scenario s;
  try {
    s = vmcs::swarm::parseScenario(vmcs::fuzz::text(data, size), "fuzz.yaml");
  } catch (const vmcs::mapping::InputError&) {
    return 0;
  }
  const std::string once = vmcs::swarm::dumpScenario(s);
  const std::string twice = vmcs::swarm::dumpScenario(vmcs::swarm::parseScenario(once, "written.yaml"));
  if (once != twice) std::abort();  // a written scenario that does not read back is a finding
  return 0;
}
