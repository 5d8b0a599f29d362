#include "vmcs/swarm/schemes.hpp"

#include "vmcs/swarm/vmcs_controller.hpp"

#include <stdexcept>

namespace vmcs::swarm {

namespace {
SchemeSpec vmcsScheme() {
  return {"vmcs",
          "decentralized APF swarm (the paper's VMCS: eq. 1-8, Algorithm 1)",
          {optionBlock<VmcsOptions>()},
          [](const Scenario& s, const mapping::Environment& env) {
            return std::make_unique<VmcsController>(vmcsOptionsFor(s), &env);
          }};
}
/// VMCS with escape methods (vmcs.escape) set by the scheme's name, "vmcs-" and the methods
/// in their canonical order (VmcsOptions::escapeName()).
SchemeSpec vmcsEscapeScheme(const std::vector<std::string>& escape, const std::string& doc) {
  VmcsOptions named;
  named.escape = escape;
  return {"vmcs-" + named.escapeName(),
          doc,
          {optionBlock<VmcsOptions>()},
          [escape](const Scenario& s, const mapping::Environment& env) {
            VmcsOptions o = vmcsOptionsFor(s);
            o.escape = escape;
            return std::make_unique<VmcsController>(std::move(o), &env);
          }};
}
}  // namespace

SchemeRegistry& SchemeRegistry::global() {
  static SchemeRegistry* r = [] {
    auto* reg = new SchemeRegistry();  // never destroyed: usable until the process ends
    reg->add(vmcsScheme());
    reg->add(vmcsEscapeScheme({"commit"},
                              "VMCS, beyond the paper: a stalled UV commits to its nearest target until it is empty "
                              "(docs/model.md, \"Escape from stalls\")"));
    reg->add(vmcsEscapeScheme({"geodesic"},
                              "VMCS, beyond the paper: eq. 5-6 along shortest paths through the known map "
                              "(docs/model.md, \"Escape from stalls\")"));
    reg->add(vmcsEscapeScheme({"yield"},
                              "VMCS, beyond the paper: a stalled UV leaves its nearest target to a UV nearer to it "
                              "(docs/model.md, \"Escape from stalls\")"));
    reg->add(vmcsEscapeScheme({"geodesic", "yield"},
                              "VMCS, beyond the paper: geodesic and yield together, shortest-path attraction and a "
                              "stalled UV leaving its target to a nearer one (docs/model.md, \"Escape from stalls\")"));
    return reg;
  }();
  return *r;
}

void SchemeRegistry::add(SchemeSpec spec) {
  if (!addIfAbsent(std::move(spec))) throw std::logic_error("scheme registered twice");
}

bool SchemeRegistry::addIfAbsent(SchemeSpec spec) {
  if (spec.name.empty() || !spec.make) throw std::logic_error("a scheme needs a name and a factory");
  const std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& s : specs_)
    if (s.name == spec.name) return false;
  specs_.push_back(std::move(spec));
  return true;
}

bool SchemeRegistry::contains(const std::string& name) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& s : specs_)
    if (s.name == name) return true;
  return false;
}

std::vector<SchemeSpec> SchemeRegistry::all() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return specs_;
}

std::string SchemeRegistry::names() const {
  std::string out;
  for (const auto& s : all()) out += (out.empty() ? "" : ", ") + s.name;
  return out;
}

void SchemeRegistry::addOptionBlocks(Scenario& s) const {
  for (const auto& spec : all())
    for (const auto& block : spec.options) s.schemeOptions.ensure(block);
}

std::unique_ptr<Controller> SchemeRegistry::make(const Scenario& s, const mapping::Environment& env) const {
  ControllerFactory f;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& spec : specs_)
      if (spec.name == s.scheme) f = spec.make;
  }
  if (!f) throw std::invalid_argument("scheme: expected one of " + names() + ", got '" + s.scheme + "'");
  return f(s, env);
}

}  // namespace vmcs::swarm
