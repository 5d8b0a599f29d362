// vmcs: command-line front end over the vmcs libraries.
#include "commands.hpp"

#include "vmcs/baselines/registry.hpp"

#include <iostream>
#include <map>

int main(int argc, char** argv) {
  vmcs::baselines::registerSchemes();  // before the commands list the schemes in --help
  CLI::App app{
      "vmcs - APF-based decentralized swarm control of unmanned vehicles (VMCS)\n"
      "Runs the paper's multi-UV collection mission and reports its metrics."};
  app.set_version_flag("--version", std::string("vmcs 0.1.0"));
  app.require_subcommand(1);
  std::map<CLI::App*, vmcs::app::Command> commands;
  auto add = [&](const char* name, const char* description, auto&& fn) {
    CLI::App* sub = app.add_subcommand(name, description);
    commands[sub] = fn(*sub);
  };
  using namespace vmcs::app;
  add("run", "Run one mission and write summary.json and CSV time series", addRunCommand);
  add("scenario", "Print a scenario (the default, or a file with overrides) as YAML", addScenarioCommand);
  add("bench", "Benchmarks: real-time factor of growing swarms (default), --sensing, --planning", addBenchCommand);
  add("map",
      "OctoMap worlds: 'map info FILE', 'map query FILE X,Y,Z', 'map generate KIND -o FILE.bt', 'map convert CLOUD -o "
      "FILE.bt'",
      addMapCommand);
  add("plan", "One OMPL path query through a map (exit 0 solved, 1 not solved, 2 bad input)", addPlanCommand);
  add("sweep", "Many missions over a parameter grid: parallel, resumable, shardable, JSON lines", addSweepCommand);
  add("db", "Write sweep results (JSON lines, e.g. merged shards) as an OMPL-layout SQLite database", addDbCommand);
  add("render", "Still (PNG) or video (MP4) of a recorded run, headless: 3d or top view (matplotlib)",
      addRenderCommand);
  add("serve", "The planning service: maps kept loaded, plan and mission requests over HTTP/JSON (docs/service.md)",
      addServeCommand);
  add("replay", "Interactive 3D replay of a recorded run as one offline HTML page (three.js)", addReplayCommand);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "vmcs: error: " << e.what() << " (see 'vmcs --help' or 'vmcs COMMAND --help')\n";
    return vmcs::app::kExitBadInput;
  }
  for (auto& [sub, fn] : commands) {
    if (sub->parsed()) return fn();
  }
  return vmcs::app::kExitBadInput;
}
