// An outside project: runs short VMCS and centralized missions through the installed libraries.
#include <vmcs/baselines/registry.hpp>
#include <vmcs/swarm/mission.hpp>

#include <iostream>

int main() {
  vmcs::baselines::registerSchemes();
  int bad = 0;
  for (const char* scheme : {"vmcs", "centralized"}) {
    vmcs::swarm::Scenario s;
    s.scheme = scheme;
    s.time.timeout = 3.0;
    const auto r = vmcs::swarm::runMission(s);
    std::cout << "consumer: " << scheme << ", " << r.numUvs << " UVs, " << r.steps << " steps\n";
    bad += r.steps == 300 ? 0 : 1;
  }
  return bad;
}
