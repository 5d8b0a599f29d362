#pragma once
/// @file
/// Options a control scheme owns. Each block is a plain struct of the scheme's module
/// that declares its own settings; a scenario keeps one block per section (the
/// scheme's part of the scenario file, e.g. `vmcs:` or `routes:`) without knowing the
/// types, so a scheme added outside this module brings its options with it.
///
/// A block type T provides:
///   static constexpr const char* kSection = "routes";      // dotted: "network.delay"
///   void describe(SettingList& section);                   // keys relative to kSection
/// and optionally
///   void validate(const Scenario& s) const;                // relations with other fields
///
/// Thread-safety rule: blocks are values; a scenario and its blocks are used from one
/// thread at a time (copies are independent).

#include "vmcs/swarm/settings.hpp"

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <typeindex>
#include <typeinfo>
#include <utility>
#include <vector>

namespace vmcs::swarm {

struct Scenario;

/// A type-erased options block (see the file comment).
class SchemeOptions {
 public:
  virtual ~SchemeOptions() = default;
  [[nodiscard]] virtual std::unique_ptr<SchemeOptions> clone() const = 0;
  /// Declares the block's settings into @p section (keys relative to the section).
  virtual void describe(SettingList& section) = 0;
  /// Throws std::invalid_argument("key: expected ..., got ...") for a relation that fails.
  virtual void validate(const Scenario& s) const = 0;
  [[nodiscard]] virtual std::type_index type() const = 0;
};

namespace detail {
template <class T, class = void>
struct HasValidate : std::false_type {};
template <class T>
struct HasValidate<T, std::void_t<decltype(std::declval<const T&>().validate(std::declval<const Scenario&>()))>>
    : std::true_type {};
}  // namespace detail

/// The block holding a T.
template <class T>
class SchemeOptionsOf final : public SchemeOptions {
 public:
  T value;
  SchemeOptionsOf() = default;
  explicit SchemeOptionsOf(T v) : value(std::move(v)) {}
  [[nodiscard]] std::unique_ptr<SchemeOptions> clone() const override {
    return std::make_unique<SchemeOptionsOf<T>>(value);
  }
  void describe(SettingList& section) override { value.describe(section); }
  void validate(const Scenario& s) const override {
    if constexpr (detail::HasValidate<T>::value) value.validate(s);
  }
  [[nodiscard]] std::type_index type() const override { return typeid(T); }
};

/// How a registry row makes the default block of a section.
struct OptionBlockSpec {
  std::string section;  ///< T::kSection
  std::function<std::unique_ptr<SchemeOptions>()> make;
};

/// The spec of block type T.
template <class T>
[[nodiscard]] OptionBlockSpec optionBlock() {
  return {T::kSection, [] { return std::make_unique<SchemeOptionsOf<T>>(); }};
}

/// The blocks of one scenario, by section, in the order they were added. Copies are deep.
class OptionBlocks {
 public:
  OptionBlocks() = default;
  OptionBlocks(const OptionBlocks& o);
  OptionBlocks& operator=(const OptionBlocks& o);
  OptionBlocks(OptionBlocks&&) noexcept = default;
  OptionBlocks& operator=(OptionBlocks&&) noexcept = default;
  ~OptionBlocks() = default;

  /// The T block, made with T's defaults if absent.
  template <class T>
  [[nodiscard]] T& get() {
    SchemeOptions* b = find(T::kSection);
    if (b == nullptr) b = add(T::kSection, std::make_unique<SchemeOptionsOf<T>>());
    return cast<T>(*b);
  }
  /// The T block, or T's defaults if the scenario has none.
  template <class T>
  [[nodiscard]] const T& get() const {
    static const T defaults{};
    const SchemeOptions* b = find(T::kSection);
    return b == nullptr ? defaults : cast<T>(const_cast<SchemeOptions&>(*b));
  }
  /// Adds the block of @p spec with its defaults if the section has none.
  void ensure(const OptionBlockSpec& spec);
  /// Declares every block's settings under its section.
  void describe(SettingList& list);
  /// Runs every block's validate().
  void validate(const Scenario& s) const;
  [[nodiscard]] std::vector<std::string> sections() const;

 private:
  [[nodiscard]] SchemeOptions* find(const std::string& section) const;
  SchemeOptions* add(const std::string& section, std::unique_ptr<SchemeOptions> b);
  template <class T>
  static T& cast(SchemeOptions& b) {
    if (b.type() != typeid(T))
      throw std::logic_error(std::string("options section ") + T::kSection + " holds another type");
    return static_cast<SchemeOptionsOf<T>&>(b).value;
  }
  std::vector<std::pair<std::string, std::unique_ptr<SchemeOptions>>> blocks_;
};

}  // namespace vmcs::swarm
