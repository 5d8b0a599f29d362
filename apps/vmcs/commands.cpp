#include "commands.hpp"

#include "vmcs/mapping/environment.hpp"

#include <iostream>
#include <stdexcept>

namespace vmcs::app {

int reportErrors(const char* name, const std::function<int()>& body) {
  try {
    return body();
  } catch (const mapping::InputError& e) {  // a scenario, map, recording or output folder
    std::cerr << "vmcs " << name << ": error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {  // a value out of range
    std::cerr << "vmcs " << name << ": error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "vmcs " << name << ": failed: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace vmcs::app
