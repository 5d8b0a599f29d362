#include "vmcs/swarm/scenario_io.hpp"

#include "vmcs/mapping/input_file.hpp"
#include "vmcs/swarm/schemes.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace vmcs::swarm {

namespace {
/// The one YAML document in @p text (a second document is refused: it would be ignored).
YAML::Node loadYaml(const std::string& text, const std::string& origin) {
  try {
    return loadOneYamlDocument(text, origin);
  } catch (const mapping::InputError& e) {
    throw ScenarioError(e.what());
  }
}

SettingList settingsOf(Scenario& s) { return scenarioSettings(s); }
}  // namespace

SettingList scenarioSettings(Scenario& s) {
  SchemeRegistry::global().addOptionBlocks(s);
  SettingList settings;
  s.describe(settings);
  return settings;
}

void validateScenario(const Scenario& s, const std::string& origin) {
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(origin + ": " + e.what());
  }
  const SchemeRegistry& schemes = SchemeRegistry::global();
  if (!schemes.contains(s.scheme))
    throw ScenarioError(origin + ": scheme: expected one of " + schemes.names() + ", got '" + s.scheme + "'");
}

void readScenarioOver(Scenario& s, const std::string& yamlText, const std::string& origin) {
  const YAML::Node root = loadYaml(yamlText, origin);
  const SettingList settings = settingsOf(s);
  try {
    readSettings(root, settings, origin);
  } catch (const mapping::InputError& e) {
    throw ScenarioError(e.what());
  }
  // world.size_m follows world.bounds_m; a file giving both must give them alike.
  if (s.world.bounds) {
    const Vec3 extent = s.world.bounds->size();
    const YAML::Node world = root.IsMap() ? root["world"] : YAML::Node();
    if (world.IsMap() && world["size_m"] &&
        ((extent - s.world.size).array().abs() > 1e-9 * extent.array().max(1.0)).any())
      throw ScenarioError(origin + ": world.size_m: expected the extent of world.bounds_m [" +
                          mapping::formatNumber(extent.x()) + ", " + mapping::formatNumber(extent.y()) + ", " +
                          mapping::formatNumber(extent.z()) + "] or no size_m, got [" +
                          mapping::formatNumber(s.world.size.x()) + ", " + mapping::formatNumber(s.world.size.y()) +
                          ", " + mapping::formatNumber(s.world.size.z()) + "]");
    s.world.size = extent;
  }
}

void setScenarioKey(Scenario& s, const std::string& key, const std::string& yamlValue, const std::string& origin) {
  const SettingList settings = settingsOf(s);
  const Setting* setting = settings.find(key);
  if (setting == nullptr)
    throw ScenarioError(origin + ": " + key + ": unknown key (docs/scenario-reference.md lists the keys)");
  try {
    readSetting(loadYaml(yamlValue, origin), *setting, origin);
  } catch (const mapping::InputError& e) {
    throw ScenarioError(e.what());
  }
  s.userSet.insert(key);
  if (key == "world.bounds_m" && s.world.bounds) s.world.size = s.world.bounds->size();
}

Scenario parseScenario(const std::string& yamlText, const std::string& origin) {
  Scenario s;
  readScenarioOver(s, yamlText, origin);
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(origin + ": " + e.what());
  }
  return s;
}

Scenario readScenarioFile(const std::string& path) {
  std::string text;
  try {
    text = mapping::readInputFile(path, mapping::kMaxTextInputBytes, "a readable YAML scenario file");
  } catch (const mapping::InputError& e) {
    throw ScenarioError(e.what());
  }
  Scenario s;
  readScenarioOver(s, text, path);
  // A map named in a scenario file is relative to that file's folder.
  for (std::string* file : {&s.world.map, &s.world.sensingPrior}) {
    if (!file->empty() && std::filesystem::path(*file).is_relative())
      *file = (std::filesystem::path(path).parent_path() / *file).lexically_normal().string();
  }
  return s;
}

Scenario withAbsoluteFilePaths(Scenario s) {
  for (std::string* file : {&s.world.map, &s.world.sensingPrior}) {
    if (!file->empty() && std::filesystem::path(*file).is_relative())
      *file = std::filesystem::absolute(*file).lexically_normal().string();
  }
  return s;
}

Scenario loadScenario(const std::string& path) {
  Scenario s = readScenarioFile(path);
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(path + ": " + e.what());
  }
  return s;
}

std::string dumpScenario(const Scenario& scenario) {
  Scenario s = scenario;
  const SettingList settings = settingsOf(s);
  std::string header = "vmcs scenario; units in the key names (_m metres, _s seconds, _mps m/s) or in [ ]";
  if (!scenario.fitted.empty()) {
    header += "\nfitted to the map " + scenario.world.map + ":";
    for (const std::string& line : scenario.fitted) header += "\n  " + line;
  }
  return writeSettings(settings, header);
}

std::string scenarioReference() {
  Scenario s;
  const SettingList settings = settingsOf(s);
  std::ostringstream os;
  os << "# Scenario reference\n\n"
     << "Every key of a scenario file, generated from the declarations in the code by\n"
     << "`vmcs scenario --reference` (a test holds this file to that output). Defaults are\n"
     << "the embedded default scenario (`vmcs scenario`). Sections other than world, uvs,\n"
     << "mission, network, time and sensor belong to a scheme:";
  for (const auto& spec : SchemeRegistry::global().all()) {
    if (spec.options.empty()) continue;
    os << " " << spec.name << " reads";
    for (std::size_t k = 0; k < spec.options.size(); ++k)
      os << (k ? ", " : " ") << "`" << spec.options[k].section << "`";
    os << ";";
  }
  os << " the others ignore them.\n\n" << settingsReference(settings);
  return os.str();
}

}  // namespace vmcs::swarm
