// The map loader on arbitrary bytes: header, stream validation, OctoMap's reader, the grid.
#include "fuzz_common.hpp"
#include "vmcs/mapping/occupancy_world.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    // A 16 MiB grid cap keeps every input fast; the cap's own check is what is exercised.
    const auto w = vmcs::mapping::OccupancyWorld::fromBytes(vmcs::fuzz::text(data, size), "fuzz.bt",
                                                            vmcs::mapping::UnknownPolicy::Occupied, 16ULL << 20);
    // Queries on whatever loaded: a ray through the middle and a clearance lookup.
    const auto b = w->bounds();
    const vmcs::mapping::Vec3 mid = 0.5 * (b.min + b.max);
    (void)w->castRay(b.min, (b.max - b.min).normalized(), (b.max - b.min).norm());
    (void)w->clearance(mid);
    (void)w->isFree(mid, 0.5);
  } catch (const vmcs::mapping::InputError&) {}
  return 0;
}
