#include "vmcs/swarm/recording.hpp"

#include "vmcs/mapping/input_file.hpp"
#include "vmcs/mapping/output_file.hpp"
#include "vmcs/swarm/scenario_io.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>

namespace vmcs::swarm {

namespace fs = std::filesystem;

// The files are little-endian; so is every machine we build for (x86-64, arm64).
static_assert(std::endian::native == std::endian::little, "recording I/O assumes a little-endian host");

namespace {

constexpr std::uint32_t kFrameMagic = 0x52464d56;  // "VMFR"
constexpr std::size_t kFrameHeaderBytes = 28;
constexpr std::size_t kUvBytes = 28;
constexpr std::size_t kSpawnBytes = 24;
constexpr std::size_t kUpdateBytes = 8;
constexpr std::uint32_t kObstacleMagic = 0x424f4d56;  // "VMOB"
constexpr std::uint32_t kSensedMagic = 0x4e534d56;    // "VMSN"
constexpr std::size_t kSensedCellBytes = 16;

template <class T>
void put(std::vector<std::uint8_t>& b, T v) {
  const std::size_t at = b.size();
  b.resize(at + sizeof(T));
  std::memcpy(b.data() + at, &v, sizeof(T));
}

template <class T>
T get(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

std::int16_t hopSlot(const HopSet& h, int k) {
  if (k >= h.size) return kNoHop;
  const std::int32_t id = h.ids[static_cast<std::size_t>(k)];
  return static_cast<std::int16_t>(std::clamp<std::int32_t>(id, -1, std::numeric_limits<std::int16_t>::max()));
}

nlohmann::json vec(const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

std::vector<std::uint8_t> readAll(const fs::path& p) {
  try {
    const std::string bytes =
        mapping::readInputFile(p.string(), mapping::kMaxRecordingFileBytes, "a file written by 'vmcs run --record'");
    return {bytes.begin(), bytes.end()};
  } catch (const mapping::InputError& e) {
    throw RecordingError(e.what());
  }
}

/// The record count of a counted file @p b (read from @p path): a u32 @p magic, a u32 count,
/// then count records of @p recordBytes each (obstacles.bin, sensed.bin). Throws
/// RecordingError naming the file when the magic or the size does not match.
std::uint32_t countedRecords(const std::vector<std::uint8_t>& b, const fs::path& path, std::uint32_t magic,
                             const std::string& what, std::size_t recordBytes) {
  if (b.size() < 8 || get<std::uint32_t>(b.data()) != magic) throw RecordingError(path.string() + ": expected " + what);
  const auto count = get<std::uint32_t>(b.data() + 4);
  const std::uint64_t want = 8 + std::uint64_t{recordBytes} * count;
  if (b.size() != want)
    throw RecordingError(path.string() + ": expected " + std::to_string(want) + " bytes, found " +
                         std::to_string(b.size()));
  return count;
}
}  // namespace

void encodeFrame(const RecordedFrame& f, std::vector<std::uint8_t>& b) {
  put(b, kFrameMagic);
  put(b, f.time);
  put(b, static_cast<std::uint32_t>(f.spawns.size()));
  put(b, static_cast<std::uint32_t>(f.updates.size()));
  put(b, f.obstacleCollisions);
  put(b, f.uvContacts);
  for (const RecordedUv& u : f.uvs) {
    put(b, u.x);
    put(b, u.y);
    put(b, u.z);
    put(b, u.load);
    put(b, u.believedHops);
    put(b, u.trueHops);
    put(b, u.nextHops[0]);
    put(b, u.nextHops[1]);
    put(b, u.flags);
    put(b, std::uint8_t{0});
    put(b, std::uint16_t{0});
  }
  for (const RecordedSpawn& s : f.spawns) {
    put(b, s.id);
    put(b, s.x);
    put(b, s.y);
    put(b, s.z);
    put(b, s.initialLoad);
    put(b, s.spawnTime);
  }
  for (const RecordedUpdate& u : f.updates) {
    put(b, u.id);
    put(b, u.remaining);
  }
}

void encodeFrames(std::span<const RecordedFrame> frames, std::vector<std::uint8_t>& b) {
  for (const RecordedFrame& f : frames) encodeFrame(f, b);
}

RecordingWriter::RecordingWriter(const fs::path& dir, const Simulator& sim, const mapping::Environment& env,
                                 double interval)
    : dir_(dir) {
  const Scenario& s = sim.scenario();
  if (!(interval > 0.0) || !std::isfinite(interval)) {
    throw std::invalid_argument("record interval: expected a positive number of seconds, got " +
                                mapping::formatNumber(interval));
  }
  every_ = std::max<long long>(1, std::llround(interval / s.time.dt));
  if (s.uvs.count > std::numeric_limits<std::int16_t>::max()) {
    throw std::invalid_argument("uvs.count: recordings hold at most 32767 UVs");
  }
  const fs::path binPath = dir_ / kRecordingFramesFile;
  bin_.open(binPath, std::ios::binary | std::ios::trunc);
  if (!bin_) throw OutputError(binPath.string() + ": cannot write file");
  pendingFlags_.assign(static_cast<std::size_t>(s.uvs.count), 0);

  const mapping::Aabb box = env.bounds();
  const mapping::VoxelSet vox = env.surfaceVoxels();
  std::vector<std::uint8_t> ob;
  put(ob, kObstacleMagic);
  put(ob, static_cast<std::uint32_t>(vox.cells.size()));
  for (const auto& c : vox.cells) {
    for (int a : c) {
      if (a < 0 || a > std::numeric_limits<std::uint16_t>::max())
        throw std::invalid_argument("map grid too large to record");
      put(ob, static_cast<std::uint16_t>(a));
    }
  }
  const fs::path obPath = dir_ / kRecordingObstaclesFile;
  std::ofstream of(obPath, std::ios::binary | std::ios::trunc);
  of.write(reinterpret_cast<const char*>(ob.data()), static_cast<std::streamsize>(ob.size()));
  if (!of)
    mapping::throwWriteFailure<OutputError>(obPath.string() + ": write failed",
                                            mapping::writeFailureCause(errno, obPath));

  header_ = {
      {"format", kRecordingFormat},
      {"version", kRecordingVersion},
      {"byte_order", "little"},
      {"scheme", s.scheme},
      {"seed", s.seed},
      {"num_uvs", s.uvs.count},
      {"dt_s", s.time.dt},
      {"frame_interval_s", static_cast<double>(every_) * s.time.dt},
      {"capacity", s.uvs.capacity},
      {"body_radius_m", s.uvs.bodyRadius},
      {"comm_range_m", s.network.commRange},
      {"pickup_distance_m", s.mission.pickupDistance},
      {"station_distance_m", s.mission.stationDistance},
      {"load_range", nlohmann::json::array({s.mission.loadMin, s.mission.loadMax})},
      {"world",
       {{"min_m", vec(box.min)}, {"max_m", vec(box.max)}, {"map", s.world.map}, {"description", env.describe()}}},
      {"gateway_m", vec(s.gatewayPosition())},
      {"station_m", vec(s.stationPosition())},
      {"obstacles",
       {{"file", kRecordingObstaclesFile},
        {"resolution_m", vox.resolution},
        {"origin_m", vec(vox.origin)},
        {"count", vox.cells.size()},
        {"cells", "surface"}}},
      {"frames_file", kRecordingFramesFile},
  };
}

void RecordingWriter::onDecided(const StepView& sim, double t) {
  const auto& col = sim.colliding();
  const auto& con = sim.inContact();
  for (std::size_t i = 0; i < pendingFlags_.size(); ++i) {
    if (col[i]) pendingFlags_[i] |= kFlagObstacleCollision;
    if (con[i]) pendingFlags_[i] |= kFlagUvContact;
  }
  pollRoutes(sim, t);
  if (step_++ % every_ == 0) writeFrame(sim, t, false);
}

void RecordingWriter::pollRoutes(const StepView& sim, double t) {
  const Controller& c = sim.controller();
  if (plans_.size() != pendingFlags_.size()) plans_.assign(pendingFlags_.size(), 0);
  for (std::size_t i = 0; i < plans_.size(); ++i) {
    const RouteView v = c.route(static_cast<UvId>(i));
    if (v.plans == plans_[i]) continue;
    plans_[i] = v.plans;
    if (!routes_.is_open()) {
      const fs::path p = dir_ / kRecordingRoutesFile;
      routes_.open(p, std::ios::trunc);
      if (!routes_) throw OutputError(p.string() + ": cannot write file");
    }
    nlohmann::json w = nlohmann::json::array();
    if (v.waypoints != nullptr)
      for (const Vec3& p : *v.waypoints)
        w.push_back({static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())});
    routes_ << nlohmann::json{{"uv", i}, {"time", t}, {"plan", v.plans}, {"reason", v.reason}, {"waypoints", w}}.dump()
            << '\n';
    ++routeLines_;
  }
}

void RecordingWriter::writeFrame(const StepView& sim, double t, bool final) {
  RecordedFrame& f = frame_;
  f.spawns.clear();
  f.updates.clear();
  f.time = t;
  f.obstacleCollisions = static_cast<std::uint32_t>(sim.collisionEvents());
  f.uvContacts = static_cast<std::uint32_t>(sim.contactEvents());
  const auto& uvs = sim.uvs();
  const auto& hops = sim.trueHops();
  const auto& bc = sim.broadcasts();
  f.uvs.resize(uvs.size());
  for (std::size_t i = 0; i < uvs.size(); ++i) {
    RecordedUv& r = f.uvs[i];
    r.x = static_cast<float>(uvs[i].position.x());
    r.y = static_cast<float>(uvs[i].position.y());
    r.z = static_cast<float>(uvs[i].position.z());
    r.load = static_cast<float>(uvs[i].load);
    const TopologyState st = i < bc.size() ? bc[i] : TopologyState{};
    r.believedHops = static_cast<std::int16_t>(std::clamp(st.hopCount, -1, 32767));
    r.trueHops = static_cast<std::int16_t>(i < hops.size() ? std::clamp(hops[i], -1, 32767) : -1);
    r.nextHops[0] = hopSlot(st.nextHops, 0);
    r.nextHops[1] = hopSlot(st.nextHops, 1);
    std::uint8_t flags = pendingFlags_[i];
    if (final) {  // the last step's move may have ended in contact
      if (sim.colliding()[i]) flags |= kFlagObstacleCollision;
    }
    if (r.trueHops > 0) flags |= kFlagConnected;
    r.flags = flags;
    pendingFlags_[i] = 0;
  }
  const auto& targets = sim.targets();
  for (std::size_t k = lastRemaining_.size(); k < targets.size(); ++k) {
    const TargetState& tg = targets[k];
    f.spawns.push_back({static_cast<std::uint32_t>(tg.id), static_cast<float>(tg.position.x()),
                        static_cast<float>(tg.position.y()), static_cast<float>(tg.position.z()),
                        static_cast<float>(tg.initialLoad), static_cast<float>(tg.spawnTime)});
    lastRemaining_.push_back(static_cast<float>(tg.initialLoad));
  }
  for (std::size_t k = 0; k < targets.size(); ++k) {
    const auto r = static_cast<float>(targets[k].remaining);
    if (r != lastRemaining_[k]) {
      f.updates.push_back({static_cast<std::uint32_t>(k), r});
      lastRemaining_[k] = r;
    }
  }
  buf_.clear();
  encodeFrame(f, buf_);
  bin_.write(reinterpret_cast<const char*>(buf_.data()), static_cast<std::streamsize>(buf_.size()));
  if (!bin_) {
    const fs::path p = dir_ / kRecordingFramesFile;
    mapping::throwWriteFailure<OutputError>(p.string() + ": write failed", mapping::writeFailureCause(errno, p));
  }
  ++frames_;
  lastFrameTime_ = t;
}

void RecordingWriter::finish(const Simulator& sim) {
  if (sim.time() > lastFrameTime_ + 1e-12) writeFrame(sim, sim.time(), true);
  bin_.flush();
  if (!bin_) {
    const fs::path p = dir_ / kRecordingFramesFile;
    mapping::throwWriteFailure<OutputError>(p.string() + ": write failed", mapping::writeFailureCause(errno, p));
  }
  bin_.close();
  if (routes_.is_open()) {
    routes_.flush();
    if (!routes_) {
      const fs::path p = dir_ / kRecordingRoutesFile;
      mapping::throwWriteFailure<OutputError>(p.string() + ": write failed", mapping::writeFailureCause(errno, p));
    }
    routes_.close();
    header_["routes"] = {{"file", kRecordingRoutesFile},
                         {"count", routeLines_},
                         {"lines", "one JSON object per plan: uv, time (s), plan (count), reason, waypoints (m)"}};
  }
  const RunSummary sum = sim.summary();
  header_["sensed"] = nullptr;
  if (const SensingMaps* maps = sim.sensingMaps()) {
    // What the station learnt, each cell with the time it was first held occupied (a cell
    // freed again by later scans is not drawn).
    const auto cells = maps->station().occupiedCells();
    std::vector<std::uint8_t> sb;
    sb.reserve(8 + kSensedCellBytes * cells.size());
    put(sb, kSensedMagic);
    put(sb, static_cast<std::uint32_t>(cells.size()));
    for (const auto& c : cells) {
      put(sb, static_cast<float>(c.centre.x()));
      put(sb, static_cast<float>(c.centre.y()));
      put(sb, static_cast<float>(c.centre.z()));
      put(sb, static_cast<float>(c.firstOccupied));
    }
    const fs::path sp = dir_ / kRecordingSensedFile;
    std::ofstream sf(sp, std::ios::binary | std::ios::trunc);
    sf.write(reinterpret_cast<const char*>(sb.data()), static_cast<std::streamsize>(sb.size()));
    sf.flush();
    if (!sf)
      mapping::throwWriteFailure<OutputError>(sp.string() + ": write failed", mapping::writeFailureCause(errno, sp));
    header_["sensed"] = {{"file", kRecordingSensedFile},
                         {"resolution_m", maps->station().resolution()},
                         {"count", cells.size()},
                         {"cells", "occupied in the station's sensed map at the end, with the time each was learnt"}};
  }
  header_["frames"] = frames_;
  header_["end_time_s"] = sim.time();
  header_["num_targets"] = sim.targets().size();
  header_["completed"] = sum.completed;
  header_["completion_time_s"] = sum.completionTime ? nlohmann::json(*sum.completionTime) : nlohmann::json(nullptr);
  header_["frame_layout"] = {{"frame_header_bytes", kFrameHeaderBytes},
                             {"uv_record_bytes", kUvBytes},
                             {"spawn_record_bytes", kSpawnBytes},
                             {"update_record_bytes", kUpdateBytes},
                             {"spec", "docs/recording.md"}};
  const fs::path p = dir_ / kRecordingHeaderFile;
  std::ofstream f(p, std::ios::trunc);
  f << header_.dump(2) << "\n";
  f.flush();
  if (!f) mapping::throwWriteFailure<OutputError>(p.string() + ": write failed", mapping::writeFailureCause(errno, p));
}

Recording readRecording(const fs::path& dir) {
  Recording rec;
  const fs::path hp = dir / kRecordingHeaderFile;
  if (!fs::exists(hp)) {
    throw RecordingError(hp.string() + ": no recording here (expected a run folder written by 'vmcs run --record')");
  }
  {
    std::string text;
    try {
      text = mapping::readInputFile(hp.string(), mapping::kMaxTextInputBytes,
                                    "a recording header written by 'vmcs run --record'");
    } catch (const mapping::InputError& e) {
      throw RecordingError(e.what());
    }
    try {
      rec.header = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      throw RecordingError(hp.string() + ": expected JSON (" + std::string(e.what()) + ")");
    }
  }
  const auto& h = rec.header;
  auto need = [&](const char* key) -> const nlohmann::json& {
    if (!h.is_object() || !h.contains(key)) throw RecordingError(hp.string() + ": missing field '" + key + "'");
    return h.at(key);
  };
  if (need("format") != kRecordingFormat)
    throw RecordingError(hp.string() + ": format: expected '" + std::string(kRecordingFormat) + "'");
  if (!need("version").is_number_integer() || need("version").get<int>() != kRecordingVersion) {
    throw RecordingError(hp.string() + ": version: expected " + std::to_string(kRecordingVersion) + ", got " +
                         need("version").dump());
  }
  const auto& nuvJ = need("num_uvs");
  const auto& nfJ = need("frames");
  const auto& ntJ = need("num_targets");
  if (!nuvJ.is_number_unsigned() || !nfJ.is_number_unsigned() || !ntJ.is_number_unsigned()) {
    throw RecordingError(hp.string() + ": num_uvs, frames, num_targets: expected non-negative integers");
  }
  const std::size_t nuv = nuvJ.get<std::size_t>(), nframes = nfJ.get<std::size_t>(), ntargets = ntJ.get<std::size_t>();

  const fs::path bp = dir / kRecordingFramesFile;
  const std::vector<std::uint8_t> b = readAll(bp);
  std::size_t at = 0;
  std::vector<bool> spawned(ntargets, false);
  double lastTime = -std::numeric_limits<double>::infinity();
  auto fail = [&](const std::string& what) {
    throw RecordingError(bp.string() + ": " + what + " (frame " + std::to_string(rec.frames.size()) + ", byte " +
                         std::to_string(at) + ")");
  };
  auto finite = [&](float v, const char* what) {
    if (!std::isfinite(v)) fail(std::string("expected a finite ") + what);
  };
  rec.frames.reserve(nframes);
  while (at < b.size()) {
    if (b.size() - at < kFrameHeaderBytes) fail("truncated frame header");
    const std::uint8_t* p = b.data() + at;
    if (get<std::uint32_t>(p) != kFrameMagic) fail("expected a frame start (VMFR)");
    RecordedFrame f;
    f.time = get<double>(p + 4);
    const auto ns = get<std::uint32_t>(p + 12), nu = get<std::uint32_t>(p + 16);
    f.obstacleCollisions = get<std::uint32_t>(p + 20);
    f.uvContacts = get<std::uint32_t>(p + 24);
    if (!std::isfinite(f.time) || f.time <= lastTime) fail("expected frame times to increase");
    lastTime = f.time;
    if (ns > ntargets || nu > ntargets) fail("target count larger than num_targets");
    const std::size_t size = kFrameHeaderBytes + nuv * kUvBytes + ns * kSpawnBytes + nu * kUpdateBytes;
    if (b.size() - at < size) fail("truncated frame");
    p += kFrameHeaderBytes;
    f.uvs.resize(nuv);
    for (RecordedUv& u : f.uvs) {
      u.x = get<float>(p);
      u.y = get<float>(p + 4);
      u.z = get<float>(p + 8);
      u.load = get<float>(p + 12);
      u.believedHops = get<std::int16_t>(p + 16);
      u.trueHops = get<std::int16_t>(p + 18);
      u.nextHops[0] = get<std::int16_t>(p + 20);
      u.nextHops[1] = get<std::int16_t>(p + 22);
      u.flags = p[24];
      finite(u.x, "position");
      finite(u.y, "position");
      finite(u.z, "position");
      finite(u.load, "load");
      for (std::int16_t hop : u.nextHops) {
        if (hop < kNoHop || hop >= static_cast<std::int64_t>(nuv)) fail("next hop out of range");
      }
      p += kUvBytes;
    }
    for (std::uint32_t k = 0; k < ns; ++k) {
      RecordedSpawn s{get<std::uint32_t>(p), get<float>(p + 4),  get<float>(p + 8),
                      get<float>(p + 12),    get<float>(p + 16), get<float>(p + 20)};
      if (s.id >= ntargets || spawned[s.id]) fail("target spawned twice or id out of range");
      finite(s.x, "target position");
      finite(s.y, "target position");
      finite(s.z, "target position");
      finite(s.initialLoad, "target load");
      spawned[s.id] = true;
      f.spawns.push_back(s);
      p += kSpawnBytes;
    }
    for (std::uint32_t k = 0; k < nu; ++k) {
      RecordedUpdate u{get<std::uint32_t>(p), get<float>(p + 4)};
      if (u.id >= ntargets || !spawned[u.id]) fail("update of a target not spawned yet");
      finite(u.remaining, "remaining load");
      f.updates.push_back(u);
      p += kUpdateBytes;
    }
    at += size;
    rec.frames.push_back(std::move(f));
  }
  if (rec.frames.size() != nframes) {
    throw RecordingError(bp.string() + ": expected " + std::to_string(nframes) + " frames (recording.json), found " +
                         std::to_string(rec.frames.size()));
  }

  const fs::path op = dir / kRecordingObstaclesFile;
  const std::vector<std::uint8_t> o = readAll(op);
  const std::uint32_t count = countedRecords(o, op, kObstacleMagic, "an obstacle file (VMOB)", 6);
  // A header field that is there must have its type: a reader of other tools' files names
  // it instead of failing inside the JSON library.
  auto number = [&](const nlohmann::json& block, const char* blockName, const char* key) {
    if (!block.contains(key)) return 0.0;
    if (!block[key].is_number())
      throw RecordingError(hp.string() + ": " + blockName + "." + key + ": expected a number, got " +
                           block[key].dump());
    return block[key].get<double>();
  };
  const auto& ob = need("obstacles");
  if (!ob.is_object())
    throw RecordingError(hp.string() + ": obstacles: expected an object {file, count, resolution_m, origin_m}");
  rec.obstacles.resolution = number(ob, "obstacles", "resolution_m");
  if (ob.contains("origin_m") && ob["origin_m"].is_array() && ob["origin_m"].size() == 3) {
    for (int a = 0; a < 3; ++a) {
      const auto& c = ob["origin_m"][static_cast<std::size_t>(a)];
      if (!c.is_number())
        throw RecordingError(hp.string() + ": obstacles.origin_m: expected [x, y, z] numbers, got " +
                             ob["origin_m"].dump());
      rec.obstacles.origin[a] = c.get<double>();
    }
  }
  rec.obstacles.cells.resize(count);
  for (std::uint32_t k = 0; k < count; ++k) {
    for (int a = 0; a < 3; ++a)
      rec.obstacles.cells[k][static_cast<std::size_t>(a)] =
          get<std::uint16_t>(o.data() + 8 + 6 * std::size_t{k} + 2 * static_cast<std::size_t>(a));
  }

  if (rec.header.contains("sensed") && rec.header["sensed"].is_object()) {
    const auto& sh = rec.header["sensed"];
    const fs::path sp = dir / kRecordingSensedFile;
    const std::vector<std::uint8_t> sb = readAll(sp);
    const std::uint32_t n = countedRecords(sb, sp, kSensedMagic, "a sensed-map file (VMSN)", kSensedCellBytes);
    rec.sensedResolution = number(sh, "sensed", "resolution_m");
    if (!(rec.sensedResolution > 0.0) || !std::isfinite(rec.sensedResolution))
      throw RecordingError(hp.string() + ": sensed.resolution_m: expected a positive cell edge");
    rec.sensed.resize(n);
    for (std::uint32_t k = 0; k < n; ++k) {
      const std::uint8_t* c = sb.data() + 8 + kSensedCellBytes * k;
      RecordedSensedCell& cell = rec.sensed[k];
      cell = {get<float>(c), get<float>(c + 4), get<float>(c + 8), get<float>(c + 12)};
      if (!std::isfinite(cell.x) || !std::isfinite(cell.y) || !std::isfinite(cell.z) || !std::isfinite(cell.time))
        throw RecordingError(sp.string() + ": cell " + std::to_string(k) + " (byte " +
                             std::to_string(8 + kSensedCellBytes * k) + "): expected finite numbers");
    }
  }
  if (rec.header.contains("routes") && rec.header["routes"].is_object()) {
    const fs::path rp = dir / kRecordingRoutesFile;
    std::string text;
    try {
      text = mapping::readInputFile(rp.string(), mapping::kMaxResultsFileBytes, "the routes of a recording");
    } catch (const mapping::InputError& e) {
      throw RecordingError(e.what());
    }
    std::istringstream in(text);
    int line = 0;
    for (std::string l; std::getline(in, l);) {
      ++line;
      if (l.empty()) continue;
      const std::string where = rp.string() + ": line " + std::to_string(line);
      RecordedRoute r;
      try {
        const auto j = nlohmann::json::parse(l);
        const auto uv = j.at("uv").get<long long>();
        if (uv < 0 || static_cast<std::size_t>(uv) >= nuv)
          throw RecordingError(where + ": uv: expected a UV id below " + std::to_string(nuv));
        r.uv = static_cast<std::uint32_t>(uv);
        r.time = j.at("time").get<double>();
        r.plan = j.at("plan").get<std::uint64_t>();
        r.reason = j.at("reason").get<std::string>();
        for (const auto& w : j.at("waypoints")) {
          const std::array<float, 3> p{w.at(0).get<float>(), w.at(1).get<float>(), w.at(2).get<float>()};
          if (w.size() != 3 || !std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
            throw RecordingError(where + ": waypoints: expected [x, y, z] of finite numbers");
          r.waypoints.push_back(p);
        }
      } catch (const RecordingError&) {
        throw;
      } catch (const std::exception& e) {
        throw RecordingError(where + ": expected {uv, time, plan, reason, waypoints} (" + e.what() + ")");
      }
      if (!std::isfinite(r.time) || (!rec.routes.empty() && r.time < rec.routes.back().time))
        throw RecordingError(where + ": time: expected finite times in order");
      rec.routes.push_back(std::move(r));
    }
  }
  return rec;
}

std::vector<RecordedFrame> thinFrames(const std::vector<RecordedFrame>& frames, std::size_t maxFrames) {
  if (frames.size() <= maxFrames || maxFrames < 2) return frames;
  std::vector<RecordedFrame> out;
  out.reserve(maxFrames);
  std::vector<RecordedSpawn> spawns;
  std::map<std::uint32_t, float> updates;
  std::vector<std::uint8_t> flags(frames.front().uvs.size(), 0);
  std::size_t next = 0;  // index of the next output frame
  const double span = static_cast<double>(frames.size() - 1);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const RecordedFrame& f = frames[i];
    spawns.insert(spawns.end(), f.spawns.begin(), f.spawns.end());
    for (const auto& u : f.updates) updates[u.id] = u.remaining;
    for (std::size_t k = 0; k < flags.size(); ++k)
      flags[k] = static_cast<std::uint8_t>(flags[k] | (f.uvs[k].flags & (kFlagObstacleCollision | kFlagUvContact)));
    const auto keepAt =
        static_cast<std::size_t>(std::llround(static_cast<double>(next) * span / static_cast<double>(maxFrames - 1)));
    if (i < keepAt) continue;
    RecordedFrame k = f;
    k.spawns = std::move(spawns);
    k.updates.clear();
    for (const auto& [id, r] : updates) k.updates.push_back({id, r});
    for (std::size_t u = 0; u < flags.size(); ++u)
      k.uvs[u].flags = static_cast<std::uint8_t>((k.uvs[u].flags & kFlagConnected) | flags[u]);
    out.push_back(std::move(k));
    spawns.clear();
    updates.clear();
    std::fill(flags.begin(), flags.end(), 0);
    ++next;
  }
  return out;
}

RunFolder::RunFolder(const std::filesystem::path& folder, Simulator& sim, const mapping::Environment& env,
                     std::optional<double> recordRate, const std::string& rateField)
    : sim_(sim) {
  const double dt = sim.scenario().time.dt;
  if (recordRate && (!(*recordRate > 0.0) || !std::isfinite(*recordRate) || *recordRate * dt > 1.0 + 1e-9)) {
    throw ScenarioError(rateField + ": expected a rate in (0, " + mapping::formatNumber(1.0 / dt) +
                        "] Hz (at most one frame per step of " + mapping::formatNumber(dt) + " s), got " +
                        mapping::formatNumber(*recordRate));
  }
  out_ = std::make_unique<StagedDirectory>(folder);
  if (recordRate) {
    recorder_ = std::make_unique<RecordingWriter>(out_->path(), sim, env, 1.0 / *recordRate);
    sim.addObserver(*recorder_);
  }
}

RunFolder::~RunFolder() {
  if (recorder_) sim_.removeObserver(*recorder_);
}

void RunFolder::commit() {
  writeRunOutputs(sim_, out_->path());
  if (recorder_) recorder_->finish(sim_);
  out_->commit();
}

}  // namespace vmcs::swarm
