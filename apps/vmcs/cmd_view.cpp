// vmcs render (matplotlib stills and videos) / vmcs replay (self-contained three.js page).
#include "commands.hpp"

#include "vmcs/mapping/output_file.hpp"
#include "vmcs/swarm/recording.hpp"

#include <boost/archive/iterators/base64_from_binary.hpp>
#include <boost/archive/iterators/transform_width.hpp>
#include <nlohmann/json.hpp>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace vmcs::app {

namespace fs = std::filesystem;

namespace {

fs::path dataFile(const std::string& name, const char* what) {
  fs::path p = dataDir() / name;
  if (!fs::exists(p)) {
    throw std::runtime_error(p.string() + ": " + what + " not found (build the project, or set VMCS_DATA_DIR)");
  }
  return p;
}

std::string readText(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw std::runtime_error(p.string() + ": cannot read");
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

std::string base64(const std::vector<std::uint8_t>& bytes) {
  using namespace boost::archive::iterators;
  using It = base64_from_binary<transform_width<const std::uint8_t*, 6, 8>>;
  std::string s(It(bytes.data()), It(bytes.data() + bytes.size()));
  s.append((3 - bytes.size() % 3) % 3, '=');
  return s;
}

/// The output's folder must exist and be writable (checked before any work).
void checkOutputFolder(const fs::path& out) {
  const fs::path dir = fs::absolute(out).parent_path();
  if (!fs::is_directory(dir))
    throw swarm::OutputError(out.string() + ": output folder " + dir.string() + " does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw swarm::OutputError(out.string() + ": output folder " + dir.string() + " is not writable");
}

int runProcess(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0) {
    throw std::runtime_error(argv[0] +
                             ": cannot start (Debian's python3 with python3-matplotlib is needed; set VMCS_PYTHON)");
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) < 0) throw std::runtime_error("waitpid failed");
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace

Command addRenderCommand(CLI::App& app) {
  struct Opts {
    std::string runDir, output, view = "3d";
    std::optional<double> time, start, end;
    double trail = 10.0, fps = 10.0, speed = 1.0;
    int width = 1600, height = 1200, dpi = 150;
    bool video = false, noLabels = false, noSensed = false, noRoutes = false, progress = false;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("run_dir", o->runDir, "Run folder written by 'vmcs run --record'")->required();
  app.add_option("-o,--output", o->output, "Output file: .png for a still, .mp4 with --video")->required();
  app.add_option("--time", o->time, "Simulated time of the still in s (default: the last frame)");
  app.add_option("--view", o->view,
                 "3d (perspective, obstacles as voxels) or top (plan view, obstacles shaded by height)")
      ->check(CLI::IsMember({"3d", "top"}))
      ->capture_default_str();
  app.add_option("--trail", o->trail, "Trajectory window before the frame, s")
      ->check(CLI::Range(0.0, 1e9))
      ->capture_default_str();
  app.add_option("--width", o->width, "Image width, pixels")->check(CLI::Range(64, 8000))->capture_default_str();
  app.add_option("--height", o->height, "Image height, pixels")->check(CLI::Range(64, 8000))->capture_default_str();
  app.add_option("--dpi", o->dpi, "Resolution for text and line widths")
      ->check(CLI::Range(20, 1200))
      ->capture_default_str();
  app.add_flag("--no-labels", o->noLabels, "Leave out the 'id:load' labels of the UVs");
  app.add_flag("--no-sensed", o->noSensed,
               "Leave out the station's sensed map (drawn, cell by cell as the station learnt it, for runs with "
               "world.sensing_map)");
  app.add_flag("--no-routes", o->noRoutes,
               "Leave out the planned routes (current dashed, replaced ones within --trail faded) and replan "
               "markers of centralized-ompl runs");
  app.add_flag("--video", o->video, "Write an MP4 video (ffmpeg, H.264) of the mission instead of a still");
  app.add_option("--fps", o->fps, "Video frames per second")->check(CLI::Range(0.1, 240.0))->capture_default_str();
  app.add_option("--speed", o->speed, "Video: simulated seconds per video second")
      ->check(CLI::Range(1e-3, 1e6))
      ->capture_default_str();
  app.add_option("--start", o->start, "Video start, simulated s (default: first frame)");
  app.add_option("--end", o->end, "Video end, simulated s (default: last frame)");
  app.add_flag("--progress", o->progress, "Video: frame counter on stderr");
  return [o]() -> int {
    return reportErrors("render", [&]() -> int {
      const swarm::Recording rec = swarm::readRecording(o->runDir);  // validates before any drawing
      const double t0 = rec.frames.front().time, t1 = rec.frames.back().time;
      for (const auto& [name, v] : {std::pair{"--time", o->time}, {"--start", o->start}, {"--end", o->end}}) {
        if (v && !(std::isfinite(*v) && *v >= t0 - 1e-9 && *v <= t1 + 1e-9)) {
          throw swarm::RecordingError(std::string(name) + ": expected a time in [" + num(t0) + ", " + num(t1) +
                                      "] s (the recording), got " + num(*v));
        }
      }
      const std::string ext = fs::path(o->output).extension().string();
      if (o->video ? ext != ".mp4" : ext != ".png") {
        throw swarm::OutputError("--output: expected a file name ending in " +
                                 std::string(o->video ? ".mp4 (with --video)" : ".png") + ", got '" + o->output + "'");
      }
      checkOutputFolder(o->output);
      const char* py = std::getenv("VMCS_PYTHON");
      std::vector<std::string> argv = {py != nullptr && *py != '\0' ? py : "/usr/bin/python3",
                                       dataFile("python/vmcs_render.py", "renderer").string(),
                                       o->runDir,
                                       "-o",
                                       o->output,
                                       "--view",
                                       o->view,
                                       "--trail",
                                       num(o->trail),
                                       "--width",
                                       std::to_string(o->width),
                                       "--height",
                                       std::to_string(o->height),
                                       "--dpi",
                                       std::to_string(o->dpi)};
      if (o->time) argv.insert(argv.end(), {"--time", num(*o->time)});
      if (o->noLabels) argv.emplace_back("--no-labels");
      if (o->noSensed) argv.emplace_back("--no-sensed");
      if (o->noRoutes) argv.emplace_back("--no-routes");
      if (o->video) argv.insert(argv.end(), {"--video", "--fps", num(o->fps), "--speed", num(o->speed)});
      if (o->start) argv.insert(argv.end(), {"--start", num(*o->start)});
      if (o->end) argv.insert(argv.end(), {"--end", num(*o->end)});
      if (o->progress) argv.emplace_back("--progress");
      return runProcess(argv);
    });
  };
}

Command addReplayCommand(CLI::App& app) {
  struct Opts {
    std::string runDir, output = "replay.html", title;
    std::size_t maxFrames = 5000;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("run_dir", o->runDir, "Run folder written by 'vmcs run --record'")->required();
  app.add_option("-o,--output", o->output, "The page to write (one self-contained HTML file; works offline)")
      ->capture_default_str();
  app.add_option("--max-frames", o->maxFrames,
                 "Keep at most this many frames, evenly spaced (0 = all); bounds the page size of long runs")
      ->capture_default_str();
  app.add_option("--title", o->title, "Page title (default: scheme, seed and run folder)");
  return [o]() -> int {
    return reportErrors("replay", [&]() -> int {
      swarm::Recording rec = swarm::readRecording(o->runDir);
      checkOutputFolder(o->output);
      const std::string tpl = readText(dataFile("replay/replay.html", "replay page template"));
      const std::string js = readText(dataFile("replay/replay-viewer.js", "replay viewer bundle (three.js)"));
      const std::size_t before = rec.frames.size();
      if (o->maxFrames > 0 && o->maxFrames < 2)
        throw swarm::RecordingError("--max-frames: expected 0 (all) or at least 2");
      const auto frames = o->maxFrames == 0 ? rec.frames : swarm::thinFrames(rec.frames, o->maxFrames);
      std::vector<std::uint8_t> fb, ob;
      swarm::encodeFrames(frames, fb);
      for (const auto& c : rec.obstacles.cells) {
        for (int a : c) {  // u16, little-endian, as in obstacles.bin (readRecording checked the range)
          ob.push_back(static_cast<std::uint8_t>(a & 0xff));
          ob.push_back(static_cast<std::uint8_t>((a >> 8) & 0xff));
        }
      }
      // The station's sensed map: f32 x, y, z, time per cell, as in sensed.bin.
      std::vector<std::uint8_t> sb;
      for (const auto& c : rec.sensed) {
        for (float v : {c.x, c.y, c.z, c.time}) {
          std::uint32_t bits = 0;
          std::memcpy(&bits, &v, sizeof bits);
          for (int k = 0; k < 4; ++k) sb.push_back(static_cast<std::uint8_t>((bits >> (8 * k)) & 0xff));
        }
      }
      nlohmann::json header = rec.header;
      header["frames"] = frames.size();
      header["frames_recorded"] = before;
      const std::string title = o->title.empty() ? "vmcs replay: " + header.value("scheme", std::string("?")) +
                                                       ", seed " + header["seed"].dump() + " (" + o->runDir + ")"
                                                 : o->title;
      // Planned routes (centralized-ompl): every plan, the viewer shows the current and past ones.
      nlohmann::json routes = nlohmann::json::array();
      for (const auto& r : rec.routes)
        routes.push_back({{"uv", r.uv}, {"time", r.time}, {"reason", r.reason}, {"waypoints", r.waypoints}});
      nlohmann::json payload = {{"header", header},         {"routes", routes},
                                {"frames_b64", base64(fb)}, {"obstacles_b64", base64(ob)},
                                {"sensed_b64", base64(sb)}, {"title", title}};
      std::string data = payload.dump();
      for (std::size_t p = data.find("</"); p != std::string::npos; p = data.find("</", p + 2))
        data.replace(p, 2, "<\\/");
      std::string page = tpl;
      auto fill = [&](const std::string& key, const std::string& value) {
        const auto p = page.find(key);
        if (p == std::string::npos) throw std::runtime_error("replay template lacks " + key);
        page.replace(p, key.size(), value);
      };
      std::string jsSafe = js;
      for (std::size_t p = jsSafe.find("</script"); p != std::string::npos; p = jsSafe.find("</script", p + 2))
        jsSafe.replace(p, 2, "<\\/");
      std::string titleHtml;
      for (char c : title) titleHtml += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
      fill("@VMCS_TITLE@", titleHtml);
      fill("@VMCS_DATA@", data);
      fill("@VMCS_VIEWER@", jsSafe);
      mapping::writeWholeFile<swarm::OutputError>(o->output, page);
      std::cout << "vmcs replay: " << o->output << " (" << frames.size() << " of " << before << " frames, "
                << rec.obstacles.cells.size() << " obstacle voxels, "
                << (rec.sensed.empty() ? std::string() : std::to_string(rec.sensed.size()) + " sensed cells, ")
                << (page.size() + 512) / 1024 << " KiB; open it in a browser, works offline)\n";
      return 0;
    });
  };
}

}  // namespace vmcs::app
