// vmcs bench: real-time factor of the simulator + VMCS controller for growing swarms.
#include "commands.hpp"

#include "vmcs/baselines/registry.hpp"
#include "vmcs/mapping/environment.hpp"
#include "vmcs/swarm/simulator.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>

namespace vmcs::app {

namespace {

/// The paper's robustness mission (Sec. V-E) at a quarter of its rate (a new target
/// every 2 s per 20 UVs, a rate the swarm keeps up with, so the work stays steady)
/// scaled to @p n UVs at the density of 50 UVs in the paper's 100 x 100 x 50 m world:
/// every length of the world grows with (n / 50)^(1/3), UVs start uniformly over the
/// whole world, targets appear n / 20 times as often and are heard within D_m, so the
/// work per UV does not grow with n. Continuous targets keep the swarm busy for the
/// whole measured time.
swarm::Scenario benchScenario(int n, std::uint64_t seed, double simTime) {
  swarm::Scenario s;
  const double scale = std::cbrt(static_cast<double>(n) / 50.0);
  s.seed = seed;
  s.uvs.count = n;
  s.world.size = swarm::Vec3(100.0, 100.0, 50.0) * scale;
  s.uvs.startRadius = 0.5 * s.world.size.norm();  // the ball covers the box: uniform in the box
  s.mission.targetBroadcastRange = s.vmcs.potentials.missionRange;
  s.mission.schedule = swarm::TargetSchedule::Continuous;
  s.mission.interval = 2.0 * 20.0 / n;
  s.mission.spawnTime = std::min(2.0, 0.5 * simTime);
  s.time.timeout = simTime;
  s.time.sampleInterval = simTime;  // no per-step recording cost beyond the first row
  s.time.uvSampleInterval = simTime;
  s.syncDerived();
  return s;
}

}  // namespace

Command addBenchCommand(CLI::App& app) {
  auto sizes = std::make_shared<std::vector<int>>(std::vector<int>{10, 50, 200, 1000});
  auto simTime = std::make_shared<double>(5.0);
  auto seed = std::make_shared<std::uint64_t>(1);
  auto json = std::make_shared<std::string>();
  app.add_option("--uvs", *sizes, "Swarm sizes to measure")->capture_default_str()->delimiter(',')->check(CLI::Range(1, 100000));
  app.add_option("--sim-time", *simTime, "Simulated seconds per size")->capture_default_str()->check(CLI::Range(0.05, 3600.0));
  app.add_option("--seed", *seed, "Scenario seed")->capture_default_str();
  app.add_option("--json", *json, "Also write the results as JSON to this file");
  return [=]() -> int {
    std::cout << "vmcs bench: VMCS in open space at constant UV density (50 UVs per 100x100x50 m), "
              << "a target every 2 s x 20/N, "
              << *simTime << " s simulated per size, 10 ms steps, one thread\n";
    std::cout << std::setw(7) << "UVs" << std::setw(12) << "steps" << std::setw(12) << "wall s" << std::setw(12)
              << "RTF" << std::setw(14) << "us/step" << std::setw(16) << "ns/(UV-step)" << std::setw(10) << "slope"
              << std::setw(12) << "neighbors" << "\n";
    nlohmann::json out = nlohmann::json::array();
    double prevN = 0, prevCost = 0;
    for (int n : *sizes) {
      const swarm::Scenario s = benchScenario(n, *seed, *simTime);
      const mapping::OpenSpace env(s.world.size);
      auto controller = baselines::makeController("vmcs", s);
      swarm::Simulator sim(s, env, *controller);
      const auto t0 = std::chrono::steady_clock::now();
      sim.run();
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double steps = static_cast<double>(sim.summary().steps);
      const double perStep = wall / steps;
      const double rtf = sim.time() / wall;
      // Growth exponent of the step cost between consecutive sizes: 1 = linear.
      const double slope = prevN > 0 ? std::log(perStep / prevCost) / std::log(n / prevN) : std::nan("");
      std::cout << std::setw(7) << n << std::setw(12) << static_cast<long long>(steps) << std::setw(12) << std::fixed
                << std::setprecision(3) << wall << std::setw(12) << std::setprecision(0) << rtf << std::setw(14)
                << std::setprecision(1) << perStep * 1e6 << std::setw(16) << std::setprecision(0)
                << perStep * 1e9 / n << std::setw(10) << std::setprecision(2);
      if (std::isnan(slope)) std::cout << "-"; else std::cout << slope;
      const double nb = sim.summary().meanNeighbors;
      std::cout << std::setw(12) << std::setprecision(1) << nb << "\n" << std::defaultfloat;
      out.push_back({{"num_uvs", n}, {"steps", steps}, {"wall_time_s", wall}, {"real_time_factor", rtf},
                     {"step_cost_us", perStep * 1e6}, {"cost_per_uv_step_ns", perStep * 1e9 / n},
                     {"mean_neighbors", nb}, {"growth_exponent", std::isnan(slope) ? nlohmann::json(nullptr) : nlohmann::json(slope)}});
      prevN = n;
      prevCost = perStep;
    }
    if (!json->empty()) {
      std::ofstream f(*json);
      if (!f) {
        std::cerr << "vmcs bench: error: " << *json << ": cannot write file\n";
        return kExitBadInput;
      }
      f << out.dump(2) << "\n";
    }
    return 0;
  };
}

}  // namespace vmcs::app
