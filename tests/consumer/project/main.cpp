// An outside project: runs a short VMCS mission through the installed libraries.
#include <vmcs/baselines/registry.hpp>
#include <vmcs/mapping/environment.hpp>
#include <vmcs/swarm/simulator.hpp>

#include <iostream>

int main() {
  vmcs::swarm::Scenario s;
  s.time.timeout = 3.0;
  s.syncDerived();
  const vmcs::mapping::OpenSpace env(s.world.size);
  auto controller = vmcs::baselines::makeController("vmcs", s);
  vmcs::swarm::Simulator sim(s, env, *controller);
  sim.run();
  const auto r = sim.summary();
  std::cout << "consumer: " << r.numUvs << " UVs, " << r.steps << " steps\n";
  return r.steps == 300 ? 0 : 1;
}
