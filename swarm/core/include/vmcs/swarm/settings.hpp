#pragma once
/// @file
/// Settings declared once. A component lists its settings (key, unit, range, doc line)
/// bound to the members of one options object; that list then drives reading a YAML
/// mapping, writing it back with comments, checking values and the reference in
/// docs/scenario-reference.md. Defaults are the members' initialisers (as in OMPL's
/// ParamSet, the declaration is bound to an instance: describe a default-constructed
/// object to get the defaults).
///
/// Thread-safety rule: a SettingList holds pointers into the object it describes;
/// use it only while that object lives, from the thread that owns the object.

#include "vmcs/swarm/types.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace YAML {
class Node;
}

namespace vmcs::swarm {

/// What a setting holds, as written in a scenario file.
enum class SettingKind : std::uint8_t {
  Real,           ///< a finite number (or the setting's `word` for +inf)
  Integer,        ///< an integer
  Boolean,        ///< true / false
  Text,           ///< a string (`nullable`: `~` = empty)
  Choice,         ///< one word of `choices`
  Point,          ///< [x, y, z]
  OptionalPoint,  ///< [x, y, z], or the setting's `word` = unset
  OptionalBox,    ///< [[xmin, ymin, zmin], [xmax, ymax, zmax]], or the setting's `word` = unset
  ChoiceList,     ///< a list of words of `choices`
  TextMap,        ///< a mapping of names to scalars
};

/// Closed or open interval of allowed numbers (Real, Integer, each Point component).
struct SettingRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool loOpen = false;
  bool hiOpen = false;

  [[nodiscard]] static SettingRange any() { return {}; }
  [[nodiscard]] static SettingRange positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  [[nodiscard]] static SettingRange nonNegative() {
    return {0.0, std::numeric_limits<double>::infinity(), false, false};
  }
  [[nodiscard]] static SettingRange closed(double lo, double hi) { return {lo, hi, false, false}; }
  /// (0, hi]
  [[nodiscard]] static SettingRange upTo(double hi) { return {0.0, hi, true, false}; }
  [[nodiscard]] static SettingRange atLeast(double lo) {
    return {lo, std::numeric_limits<double>::infinity(), false, false};
  }
  [[nodiscard]] bool contains(double v) const { return (loOpen ? v > lo : v >= lo) && (hiOpen ? v < hi : v <= hi); }
  /// "a finite number > 0", "an integer in [1, 100000]", ...
  [[nodiscard]] std::string expected(bool integer) const;
};

/// Accessors of a Choice bound to an enum (or any value shown as one of a few words).
struct ChoiceBinding {
  std::function<std::string()> get;
  std::function<void(const std::string&)> set;
};

/// Where a setting's value lives.
using SettingTarget = std::variant<double*, int*, std::uint64_t*, bool*, std::string*, Vec3*, std::optional<Vec3>*,
                                   std::optional<mapping::Aabb>*, std::vector<std::string>*,
                                   std::map<std::string, std::string>*, ChoiceBinding>;

/// One setting: what the file says, what it means, and where it is stored.
struct Setting {
  std::string key;  ///< full dotted key, "mission.pickup_distance_m"
  SettingKind kind = SettingKind::Real;
  std::string unit;  ///< "m", "s", "m/s", "load units", "" (dimensionless)
  std::string doc;   ///< one line
  SettingRange range;
  std::vector<std::string> choices;  ///< Choice and ChoiceList words
  std::string word;                  ///< Real: text for +inf ("unlimited"); OptionalPoint: text for unset ("center")
  bool nullable = false;             ///< Text: `~` / empty allowed (else a non-empty string is required)
  SettingTarget target;
};

/// A list of settings being declared, under a key prefix. Rows are appended to one
/// shared vector, so sub-builders (section()) and the list they came from fill the same table.
class SettingList {
 public:
  SettingList() : rows_(std::make_shared<std::vector<Setting>>()) {}

  /// A builder whose keys are prefixed with "@p name." (nested sections).
  [[nodiscard]] SettingList section(const std::string& name) const;

  SettingList& real(const std::string& key, double& v, std::string unit, SettingRange range, std::string doc,
                    std::string infinityWord = "");
  SettingList& integer(const std::string& key, int& v, std::string unit, SettingRange range, std::string doc);
  SettingList& integer(const std::string& key, std::uint64_t& v, std::string unit, SettingRange range, std::string doc);
  SettingList& boolean(const std::string& key, bool& v, std::string doc);
  SettingList& text(const std::string& key, std::string& v, std::string doc, bool nullable = false);
  SettingList& choice(const std::string& key, std::string& v, std::vector<std::string> choices, std::string doc);
  /// An enum (or bool) shown as words: @p names pairs each value with its word.
  template <class E, std::size_t N>
  SettingList& choice(const std::string& key, E& v, const std::array<std::pair<E, const char*>, N>& names,
                      std::string doc) {
    std::vector<std::string> words;
    words.reserve(N);
    for (const auto& [value, word] : names) words.emplace_back(word);
    ChoiceBinding b{[&v, names] {
                      for (const auto& [value, word] : names)
                        if (value == v) return std::string(word);
                      return std::string("?");
                    },
                    [&v, names](const std::string& w) {
                      for (const auto& [value, word] : names)
                        if (w == word) v = value;
                    }};
    return add(key, SettingKind::Choice, "", SettingRange::any(), std::move(doc), std::move(words), "", std::move(b));
  }
  SettingList& point(const std::string& key, Vec3& v, std::string unit, SettingRange component, std::string doc);
  /// An axis-aligned box written as its two corners; @p unsetWord stands for none.
  SettingList& optionalBox(const std::string& key, std::optional<mapping::Aabb>& v, std::string unit,
                           std::string unsetWord, std::string doc);
  SettingList& optionalPoint(const std::string& key, std::optional<Vec3>& v, std::string unit, std::string unsetWord,
                             std::string doc);
  /// A list of names from @p choices, written as a flow sequence. Read also as one name (a
  /// list of it) and, when @p emptyWord is given, as that word (the empty list), so files
  /// written before a choice became a list still load.
  SettingList& choiceList(const std::string& key, std::vector<std::string>& v, std::vector<std::string> choices,
                          std::string doc, std::string emptyWord = "");
  SettingList& textMap(const std::string& key, std::map<std::string, std::string>& v, std::string doc);

  [[nodiscard]] const std::vector<Setting>& rows() const { return *rows_; }
  /// The setting with this full key, or nullptr.
  [[nodiscard]] const Setting* find(const std::string& key) const;

 private:
  SettingList& add(const std::string& key, SettingKind kind, std::string unit, SettingRange range, std::string doc,
                   std::vector<std::string> choices, std::string word, SettingTarget target);
  std::shared_ptr<std::vector<Setting>> rows_;
  std::string prefix_;
};

/// Parses a decimal integer and nothing else ("010" is ten, "0x10", "5.0" and "" are not
/// integers); false when @p text is not one or does not fit.
[[nodiscard]] bool parseDecimal(const std::string& text, long long& out);

/// What a setting holds, as the reference's type column says it ("number", "integer",
/// "[x, y, z]", ...; docs/scenario-reference.md).
[[nodiscard]] std::string settingTypeName(const Setting& s);

/// The text a setting's current value is written as ("11.7", "[1, 2, 3]", "unlimited").
[[nodiscard]] std::string settingText(const Setting& s);

/// Throws std::invalid_argument("key: expected ..., got ...") for the first setting whose
/// current value is out of its range or not one of its choices.
void checkSettings(const SettingList& list);

/// Reads the mapping @p root into the settings (absent keys keep their values). Unknown
/// keys, wrong types and out-of-range values throw mapping::InputError
/// "@p origin: key: expected ..., got ...".
void readSettings(const YAML::Node& root, const SettingList& list, const std::string& origin);

/// The one YAML document of @p text (empty text: a null node). Throws mapping::InputError
/// "ORIGIN: not valid YAML (line N): ..." for a syntax error or input the parser cannot
/// advance through, and "ORIGIN: expected one YAML document, got 2 (a second one starts at
/// line N)". Unlike YAML::LoadAll it cannot loop for ever: yaml-cpp 0.7 (Debian 12) yields
/// empty documents without consuming input for text such as ",/" (yaml-cpp issue 1040,
/// fixed upstream by PR 1319), and LoadAll collects them until memory runs out.
[[nodiscard]] YAML::Node loadOneYamlDocument(const std::string& text, const std::string& origin);

/// Reads one value into @p s (same rules and messages as readSettings()).
void readSetting(const YAML::Node& value, const Setting& s, const std::string& origin);

/// The settings as a YAML document: nested mappings in the order keys were first
/// declared, each value followed by its doc line (and unit) as a comment.
[[nodiscard]] std::string writeSettings(const SettingList& list, const std::string& headerComment);

/// A Markdown reference: one table row per setting (key, type, unit, default, allowed, doc).
[[nodiscard]] std::string settingsReference(const SettingList& list);

}  // namespace vmcs::swarm
