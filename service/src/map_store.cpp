#include "vmcs/service/map_store.hpp"

#include <chrono>
#include <functional>
#include <system_error>

namespace vmcs::service {

namespace fs = std::filesystem;

MapStore::MapStore(const fs::path& mapDir, int maxMaps) : maxMaps_(maxMaps) {
  std::error_code ec;
  dir_ = fs::canonical(mapDir, ec);
  if (ec || !fs::is_directory(dir_))
    throw mapping::InputError("--map-dir: expected an existing folder, got '" + mapDir.string() + "'");
}

void MapStore::checkName(const std::string& name, const std::string& field) const {
  const bool ok = !name.empty() && name.size() <= 128 && name.find("..") == std::string::npos && name.front() != '.' &&
                  name.find_first_not_of(
                      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                      "0123456789_.-") == std::string::npos;
  if (!ok) {
    throw RequestError(400, field,
                       field + ": expected a map name of letters, digits, '_', '-' and '.' (no path), got '" +
                           mapping::quoteValue(name) + "'");
  }
}

fs::path MapStore::resolve(const std::string& name, const std::string& field) const {
  checkName(name, field);
  std::vector<fs::path> candidates;
  const std::string ext = fs::path(name).extension().string();
  if (ext == ".bt" || ext == ".ot") {
    candidates.push_back(dir_ / name);
  } else {
    candidates.push_back(dir_ / (name + ".bt"));
    candidates.push_back(dir_ / (name + ".ot"));
  }
  for (const fs::path& c : candidates) {
    std::error_code ec;
    if (!fs::exists(c, ec)) continue;
    fs::path real = fs::canonical(c, ec);
    if (ec) continue;
    // A symlink may point anywhere: what it resolves to must still be inside the folder.
    const auto rel = real.lexically_relative(dir_);
    if (rel.empty() || rel.native().rfind("..", 0) == 0 || !fs::is_regular_file(real)) {
      throw RequestError(400, field, field + ": map '" + name + "' resolves outside the map folder; refused");
    }
    return real;
  }
  throw RequestError(404, field,
                     field + ": no map '" + name + "' in the map folder (expected " + candidates.front().string() +
                         (candidates.size() > 1 ? " or .ot" : "") + ")");
}

MapStore::Entry MapStore::load(const std::string& name, mapping::UnknownPolicy unknown) {
  const fs::path file = resolve(name, "name");
  const std::string key = fs::path(name).extension() == ".bt" || fs::path(name).extension() == ".ot"
                              ? fs::path(name).stem().string()
                              : name;
  const std::lock_guard<std::mutex> loading(loadMutex_);
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = maps_.find(key); it != maps_.end()) {
      if (it->second.world->unknownPolicy() == unknown) return it->second;
      throw RequestError(409, "unknown",
                         "unknown: map '" + key + "' is loaded with unknown cells " +
                             mapping::toString(it->second.world->unknownPolicy()) + "; DELETE /v1/maps/" + key +
                             " first to load it with '" + mapping::toString(unknown) + "'");
    }
    checkRoom();
  }
  return add(key, "map-dir", "name", [&] { return mapping::OccupancyWorld::load(file.string(), unknown); });
}

MapStore::Entry MapStore::upload(const std::string& name, const std::string& bytes, mapping::UnknownPolicy unknown) {
  checkName(name, "name");
  const std::lock_guard<std::mutex> loading(loadMutex_);
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (maps_.count(name) != 0)
      throw RequestError(409, "name", "name: a map '" + name + "' is loaded; DELETE /v1/maps/" + name + " first");
    checkRoom();
  }
  return add(name, "upload", "body",
             [&] { return mapping::OccupancyWorld::fromBytes(bytes, name + " (uploaded)", unknown); });
}

void MapStore::checkRoom() const {
  if (static_cast<int>(maps_.size()) >= maxMaps_)
    throw RequestError(409, "name",
                       "name: " + std::to_string(maxMaps_) + " maps are loaded (--max-maps); DELETE one first");
}

MapStore::Entry MapStore::add(const std::string& key, const char* source, const std::string& field,
                              const std::function<std::unique_ptr<mapping::OccupancyWorld>()>& make) {
  const auto t0 = std::chrono::steady_clock::now();
  std::shared_ptr<const mapping::OccupancyWorld> world;
  try {
    world = make();
  } catch (const mapping::InputError& e) {
    throw RequestError(422, field, field + ": " + e.what());
  }
  Entry e{key, world, source, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
  const std::lock_guard<std::mutex> lock(mutex_);
  maps_[key] = e;
  return e;
}

std::optional<MapStore::Entry> MapStore::find(const std::string& name) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  auto it = maps_.find(name);
  if (it == maps_.end()) return std::nullopt;
  return it->second;
}

MapStore::Entry MapStore::get(const std::string& name, const std::string& field) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  auto it = maps_.find(name);
  if (it == maps_.end()) {
    std::string loaded;
    for (const auto& [k, v] : maps_) loaded += (loaded.empty() ? "" : ", ") + k;
    throw RequestError(404, field,
                       field + ": no loaded map '" + mapping::quoteValue(name) + "' (loaded: " +
                           (loaded.empty() ? "none" : loaded) + "; POST /v1/maps {\"name\": ...} loads one)");
  }
  return it->second;
}

bool MapStore::remove(const std::string& name) {
  const std::lock_guard<std::mutex> lock(mutex_);
  return maps_.erase(name) > 0;
}

std::vector<MapStore::Entry> MapStore::list() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<Entry> out;
  for (const auto& [k, v] : maps_) out.push_back(v);
  return out;
}

std::size_t MapStore::size() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return maps_.size();
}

}  // namespace vmcs::service
