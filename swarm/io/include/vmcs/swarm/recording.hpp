#pragma once
/// @file
/// Mission recordings for renders and replays (`vmcs run --record`): a JSON header
/// (recording.json), a stream of binary frames (recording.bin), the obstacle voxels
/// (obstacles.bin) and, with world.sensing_map, the station's sensed map (sensed.bin). docs/recording.md specifies the
/// layout byte by byte.

#include "vmcs/mapping/environment.hpp"
#include "vmcs/swarm/run_output.hpp"
#include "vmcs/swarm/simulator.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace vmcs::swarm {

/// A recording that cannot be read (missing, truncated, inconsistent). what() names the file.
class RecordingError : public mapping::InputError {
 public:
  using mapping::InputError::InputError;
};

inline constexpr int kRecordingVersion = 1;
inline constexpr const char* kRecordingFormat = "vmcs-recording";
inline constexpr const char* kRecordingHeaderFile = "recording.json";
inline constexpr const char* kRecordingFramesFile = "recording.bin";
inline constexpr const char* kRecordingObstaclesFile = "obstacles.bin";
/// The station's sensed map (world.sensing_map): its occupied cells with the time each was learnt.
inline constexpr const char* kRecordingSensedFile = "sensed.bin";

/// The routes a planning scheme set (Controller::route()), one JSON line per plan.
inline constexpr const char* kRecordingRoutesFile = "routes.jsonl";

/// Next-hop slot value for "no next hop" (the gateway is kGatewayNode = -1).
inline constexpr std::int16_t kNoHop = -2;

/// Per-UV flag bits of a frame.
enum RecordFlags : std::uint8_t {
  kFlagConnected = 1,          ///< a real route to the gateway at the frame's time
  kFlagObstacleCollision = 2,  ///< the body touched an obstacle since the previous frame
  kFlagUvContact = 4,          ///< the body touched another UV's since the previous frame
};

/// One UV in one frame.
struct RecordedUv {
  float x = 0, y = 0, z = 0;                    ///< position, world frame, m
  float load = 0;                               ///< C_i, load units
  std::int16_t believedHops = 0;                ///< c as broadcast (topology control's belief)
  std::int16_t trueHops = -1;                   ///< hops to the gateway in the real graph, -1 = no route
  std::int16_t nextHops[2] = {kNoHop, kNoHop};  ///< H: UV ids, -1 = gateway, -2 = empty slot
  std::uint8_t flags = 0;                       ///< RecordFlags
};

/// A target appearing (first frame at or after its spawn).
struct RecordedSpawn {
  std::uint32_t id = 0;
  float x = 0, y = 0, z = 0;  ///< m
  float initialLoad = 0;      ///< load units
  float spawnTime = 0;        ///< s
};

/// A target's remaining load R_k changing (load units).
struct RecordedUpdate {
  std::uint32_t id = 0;
  float remaining = 0;
};

/// One frame: the state at `time` (sampled where uvs.csv is: before the UVs act).
struct RecordedFrame {
  double time = 0;                       ///< s
  std::uint32_t obstacleCollisions = 0;  ///< cumulative collision events so far
  std::uint32_t uvContacts = 0;          ///< cumulative UV-UV contact events (pairs) so far
  std::vector<RecordedUv> uvs;
  std::vector<RecordedSpawn> spawns;    ///< targets new since the previous frame
  std::vector<RecordedUpdate> updates;  ///< targets whose R_k changed since the previous frame
};

/// Writes a recording while a simulation runs. Attach with Simulator::addObserver(); call
/// finish() once after the run. Frames go straight to disk, so memory stays flat.
/// Thread-safety rule: one writer per simulator, used from the simulator's thread.
class RecordingWriter final : public StepObserver {
 public:
  /// Opens the files in @p dir (an existing folder, normally the staged run folder).
  /// @p interval is the frame spacing in s (rounded to whole steps, at least one).
  RecordingWriter(const std::filesystem::path& dir, const Simulator& sim, const mapping::Environment& env,
                  double interval);

  /// Called by the simulator every step at time @p t; writes a frame when one is due.
  void onDecided(const StepView& sim, double t) override;
  /// Writes the final state as the last frame and the header (recording.json).
  void finish(const Simulator& sim);

  [[nodiscard]] long long frames() const { return frames_; }

 private:
  void writeFrame(const StepView& sim, double t, bool final);
  /// Appends a line to routes.jsonl for every UV whose plan count changed since the last step.
  void pollRoutes(const StepView& sim, double t);

  std::filesystem::path dir_;
  std::ofstream bin_;
  nlohmann::json header_;
  long long every_ = 1, step_ = 0, frames_ = 0;
  std::vector<std::uint8_t> pendingFlags_;
  std::vector<float> lastRemaining_;  // per target id, for the targets already in a frame
  RecordedFrame frame_;               // reused: one frame is built at a time
  std::vector<std::uint8_t> buf_;
  double lastFrameTime_ = -1;
  std::ofstream routes_;              // opened at the first plan: reactive schemes write none
  std::vector<std::uint64_t> plans_;  // per UV, the plan count last written
  long long routeLines_ = 0;
};

/// A run's output folder as `vmcs run -o` writes it, for every front end (the CLI, Python):
/// staged beside the target and moved into place by commit(), so a run that fails or is
/// interrupted leaves the previous folder as it was; with a recording when a rate is given.
/// Thread-safety rule: one folder per simulator, used from the simulator's thread.
class RunFolder {
 public:
  /// Stages @p folder for the run of @p sim in @p env (both must outlive the folder);
  /// @p recordRate: recording frames per simulated second (unset: no recording). Throws
  /// ScenarioError naming @p rateField when the rate is not in (0, 1 / dt], before anything
  /// is created.
  RunFolder(const std::filesystem::path& folder, Simulator& sim, const mapping::Environment& env,
            std::optional<double> recordRate, const std::string& rateField);
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  /// Writes every output of the run (writeRunOutputs) and the recording's last frame and
  /// header, detaches the recorder, and moves the folder into place.
  void commit();
  /// Recording frames written so far (0 without a recording).
  [[nodiscard]] long long frames() const { return recorder_ ? recorder_->frames() : 0; }

 private:
  Simulator& sim_;
  std::unique_ptr<StagedDirectory> out_;
  std::unique_ptr<RecordingWriter> recorder_;
};

/// A plan a planning scheme made for one UV (a line of routes.jsonl): from then on the UV
/// follows these waypoints, until its next plan.
struct RecordedRoute {
  std::uint32_t uv = 0;
  double time = 0;                              ///< s: the step the plan was made in
  std::uint64_t plan = 0;                       ///< the UV's plan count (1 = its first)
  std::string reason;                           ///< why it was (re)planned: "new goal", "blocked", "retry", ...
  std::vector<std::array<float, 3>> waypoints;  ///< world frame, m; empty: the plan failed (the UV holds)
};

/// A cell of the station's sensed map in a recording.
struct RecordedSensedCell {
  float x = 0, y = 0, z = 0;  ///< cell centre, world frame, m
  float time = 0;             ///< s: when the station's map first held it occupied
};

/// A whole recording read back into memory.
struct Recording {
  nlohmann::json header;
  std::vector<RecordedFrame> frames;
  mapping::VoxelSet obstacles;  ///< the recorded surface voxels
  /// The station's sensed map at the end (world.sensing_map; else empty), cell edge sensedResolution m.
  std::vector<RecordedSensedCell> sensed;
  double sensedResolution = 0.0;
  /// Every plan of a route-planning scheme (centralized-ompl), in time order; else empty.
  std::vector<RecordedRoute> routes;
};

/// Reads and validates the recording in @p dir; throws RecordingError naming the file.
[[nodiscard]] Recording readRecording(const std::filesystem::path& dir);

/// Appends @p frame in the recording.bin layout to @p out.
void encodeFrame(const RecordedFrame& frame, std::vector<std::uint8_t>& out);
/// Appends @p frames in the recording.bin layout to @p out (for writers and replays).
void encodeFrames(std::span<const RecordedFrame> frames, std::vector<std::uint8_t>& out);

/// Keeps at most @p maxFrames of @p frames (evenly spaced, first and last kept),
/// merging target spawns and updates of dropped frames into the next kept one.
[[nodiscard]] std::vector<RecordedFrame> thinFrames(const std::vector<RecordedFrame>& frames, std::size_t maxFrames);

}  // namespace vmcs::swarm
