// The results-database importer: arbitrary JSONL rows read and, when accepted, written to a
// database (all or nothing, names checked and quoted).
#include "fuzz_common.hpp"
#include "vmcs/experiments/results_db.hpp"
#include "vmcs/mapping/environment.hpp"

#include <filesystem>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  const fs::path rows = vmcs::fuzz::scratch() / "rows.jsonl", db = vmcs::fuzz::scratch() / "r.db";
  vmcs::fuzz::writeFile(rows, vmcs::fuzz::text(data, size));
  fs::remove(db);  // each input gets a new database (an existing one is refused without --append)
  try {
    vmcs::experiments::writeResultsDb(vmcs::experiments::readResultRows({rows.string()}), db.string());
  } catch (const vmcs::mapping::InputError&) {}
  return 0;
}
