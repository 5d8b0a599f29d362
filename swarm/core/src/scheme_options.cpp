#include "vmcs/swarm/scheme_options.hpp"

namespace vmcs::swarm {

OptionBlocks::OptionBlocks(const OptionBlocks& o) {
  blocks_.reserve(o.blocks_.size());
  for (const auto& [section, b] : o.blocks_) blocks_.emplace_back(section, b->clone());
}

OptionBlocks& OptionBlocks::operator=(const OptionBlocks& o) {
  if (this != &o) {
    OptionBlocks copy(o);
    *this = std::move(copy);
  }
  return *this;
}

SchemeOptions* OptionBlocks::find(const std::string& section) const {
  for (const auto& [s, b] : blocks_)
    if (s == section) return b.get();
  return nullptr;
}

SchemeOptions* OptionBlocks::add(const std::string& section, std::unique_ptr<SchemeOptions> b) {
  blocks_.emplace_back(section, std::move(b));
  return blocks_.back().second.get();
}

void OptionBlocks::ensure(const OptionBlockSpec& spec) {
  if (find(spec.section) == nullptr) (void)add(spec.section, spec.make());
}

void OptionBlocks::describe(SettingList& list) {
  for (auto& [section, b] : blocks_) {
    SettingList sub = list.section(section);
    b->describe(sub);
  }
}

void OptionBlocks::validate(const Scenario& s) const {
  for (const auto& [section, b] : blocks_) b->validate(s);
}

std::vector<std::string> OptionBlocks::sections() const {
  std::vector<std::string> out;
  for (const auto& [s, b] : blocks_) out.push_back(s);
  return out;
}

}  // namespace vmcs::swarm
