#pragma once
/// @file
/// The maps a server holds, by name. Names resolve only inside one folder (--map-dir): no
/// path separators, no "..", and the file (after symlinks) must still be inside the folder.

#include "vmcs/mapping/occupancy_world.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace vmcs::service {

/// A request the server refuses: HTTP status, the field it names and the message.
class RequestError : public std::runtime_error {
 public:
  RequestError(int status, std::string field, const std::string& message)
      : std::runtime_error(message), status_(status), field_(std::move(field)) {}
  [[nodiscard]] int status() const { return status_; }
  [[nodiscard]] const std::string& field() const { return field_; }

 private:
  int status_;
  std::string field_;
};

/// Thread-safety rule: every method may be called from any thread; a world handed out stays
/// valid while its shared_ptr is held, even after it is unloaded.
class MapStore {
 public:
  MapStore(const std::filesystem::path& mapDir, int maxMaps);

  struct Entry {
    std::string name;
    std::shared_ptr<const mapping::OccupancyWorld> world;
    std::string source;  ///< "map-dir" or "upload"
    double loadSeconds = 0.0;
  };

  /// The file of map @p name inside the map folder (name, or name + .bt / .ot); throws
  /// RequestError 400 (@p field) for a name that leaves the folder, 404 when there is no file.
  [[nodiscard]] std::filesystem::path resolve(const std::string& name, const std::string& field) const;
  /// Loads map @p name from the folder (already loaded with the same policy: returns it).
  Entry load(const std::string& name, mapping::UnknownPolicy unknown);
  /// Loads uploaded .bt/.ot bytes as map @p name (409 if the name is taken).
  Entry upload(const std::string& name, const std::string& bytes, mapping::UnknownPolicy unknown);
  /// The loaded map @p name; RequestError 404 naming @p field when it is not loaded.
  [[nodiscard]] Entry get(const std::string& name, const std::string& field) const;
  /// The loaded map @p name, if it is loaded.
  [[nodiscard]] std::optional<Entry> find(const std::string& name) const;
  /// Unloads @p name; false when it was not loaded.
  bool remove(const std::string& name);
  [[nodiscard]] std::vector<Entry> list() const;
  [[nodiscard]] std::size_t size() const;
  [[nodiscard]] const std::filesystem::path& folder() const { return dir_; }

 private:
  void checkName(const std::string& name, const std::string& field) const;
  /// Throws 409 when --max-maps maps are loaded (call with mutex_ held).
  void checkRoom() const;
  /// Makes a world with @p make (its InputError becomes 422 naming @p field), times it, holds it as @p key.
  Entry add(const std::string& key, const char* source, const std::string& field,
            const std::function<std::unique_ptr<mapping::OccupancyWorld>()>& make);

  std::filesystem::path dir_;  // canonical
  int maxMaps_;
  mutable std::mutex mutex_;
  std::mutex loadMutex_;  // one load at a time (a map takes ~0.5 s and hundreds of MB to build)
  std::map<std::string, Entry> maps_;
};

}  // namespace vmcs::service
