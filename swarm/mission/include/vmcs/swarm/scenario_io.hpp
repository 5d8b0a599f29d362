#pragma once
/// @file
/// Scenario files (YAML): strict reading (unknown keys, wrong types, NaN and
/// out-of-range values are errors naming the field) and writing with units.

#include "vmcs/swarm/scenario.hpp"
#include "vmcs/swarm/settings.hpp"

#include <stdexcept>
#include <string>

namespace vmcs::swarm {

/// A bad scenario file or value. what() is one line: "FILE: FIELD: expected ..., got ...".
class ScenarioError : public mapping::InputError {
 public:
  using mapping::InputError::InputError;
};

/// Reads a scenario from YAML text over the defaults (absent keys keep their default),
/// validates it and returns it. @p origin names the source in error messages.
[[nodiscard]] Scenario parseScenario(const std::string& yamlText, const std::string& origin);

/// Reads YAML text over @p s (absent keys keep their values) without validating; the
/// sections of every registered scheme are known. Throws ScenarioError naming the field.
void readScenarioOver(Scenario& s, const std::string& yamlText, const std::string& origin);

/// Sets the dotted scenario key @p key from the YAML value @p yamlValue (sweep
/// parameters), without validating. Throws ScenarioError for an unknown key or a bad value.
void setScenarioKey(Scenario& s, const std::string& key, const std::string& yamlValue, const std::string& origin);

/// Reads the scenario file @p path over the defaults without validating it (flags applied
/// afterwards may change what is valid, e.g. a map changes the world box); a relative
/// world.map is made relative to the file's folder. Throws ScenarioError for unreadable
/// files, bad YAML and bad values of single keys.
[[nodiscard]] Scenario readScenarioFile(const std::string& path);
/// Reads and parses the file at @p path; a relative world.map is made relative to the
/// file's folder.
[[nodiscard]] Scenario loadScenario(const std::string& path);

/// Every setting of @p s (the blocks of every registered scheme included: added to @p s if
/// absent), bound to @p s: valid while @p s lives (SettingList's rule).
[[nodiscard]] SettingList scenarioSettings(Scenario& s);

/// The checks `vmcs run` makes before a run, after its flags: the rules between fields
/// (Scenario::validate()) and a scheme the global registry knows. Throws ScenarioError
/// "@p origin: FIELD: expected ..., got ..." (the CLI, the service and the Python module say the same).
void validateScenario(const Scenario& s, const std::string& origin);

/// The scenario as YAML with every field and its unit as a comment; parseScenario()
/// of the result gives back the same scenario.
[[nodiscard]] std::string dumpScenario(const Scenario& s);

/// @p s with its file paths (world.map, world.sensing_prior) absolute and lexically normal:
/// what is written for reading back elsewhere (a run's scenario.yaml, `vmcs scenario`), since
/// a scenario file's relative paths are read relative to the file's own folder, not the
/// working directory the paths were given in. Paths already absolute are unchanged.
[[nodiscard]] Scenario withAbsoluteFilePaths(Scenario s);

/// docs/scenario-reference.md: every key of every registered section as a Markdown
/// table (key, type, unit, default, allowed values, meaning).
[[nodiscard]] std::string scenarioReference();

}  // namespace vmcs::swarm
