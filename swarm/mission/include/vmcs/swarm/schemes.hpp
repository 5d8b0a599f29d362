#pragma once
/// @file
/// The scheme registry: a control scheme is one row {name, description, options blocks,
/// factory}. Every tool (run, sweep, db, bench, renders, the service) makes controllers
/// through it, so a scheme registered here, from any module or from user code, runs
/// everywhere. VMCS is registered from the start; baselines::registerSchemes() adds the
/// centralized schemes. No static-initialisation tricks: registration is a call.
///
/// Thread-safety rule: add() and every query lock the registry; register schemes before
/// runs start (a run looks its scheme up once, when it is set up).

#include "vmcs/swarm/controller.hpp"
#include "vmcs/swarm/scenario.hpp"

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace vmcs::swarm {

/// Makes a configured controller for @p s in @p env (which outlives the controller).
/// Throws std::invalid_argument naming the field for values the scheme cannot use.
using ControllerFactory =
    std::function<std::unique_ptr<Controller>(const Scenario& s, const mapping::Environment& env)>;

/// One registered scheme.
struct SchemeSpec {
  std::string name;                      ///< as given to --scheme / scenario `scheme:`
  std::string description;               ///< one line for --help and docs
  std::vector<OptionBlockSpec> options;  ///< the scenario sections it reads (its own options)
  ControllerFactory make;
};

class SchemeRegistry {
 public:
  /// The process-wide registry (holds "vmcs" from the start).
  [[nodiscard]] static SchemeRegistry& global();

  /// An empty registry (tests; tools build on global()).
  SchemeRegistry() = default;

  /// Adds a scheme; throws std::logic_error if the name is taken.
  void add(SchemeSpec spec);
  /// add() unless a scheme of that name exists; returns whether it was added.
  bool addIfAbsent(SchemeSpec spec);
  [[nodiscard]] bool contains(const std::string& name) const;
  /// All schemes in registration order.
  [[nodiscard]] std::vector<SchemeSpec> all() const;
  /// "vmcs, centralized, ..." for messages and --help.
  [[nodiscard]] std::string names() const;
  /// Adds the default options block of every registered scheme the scenario lacks.
  void addOptionBlocks(Scenario& s) const;
  /// A controller for s.scheme; throws std::invalid_argument("scheme: expected one of
  /// ..., got '...'") for an unknown name.
  [[nodiscard]] std::unique_ptr<Controller> make(const Scenario& s, const mapping::Environment& env) const;

 private:
  mutable std::mutex mutex_;
  std::vector<SchemeSpec> specs_;
};

}  // namespace vmcs::swarm
