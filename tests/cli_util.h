// Running the limbus program from a test, as a user would.
#pragma once

#include <array>
#include <cstdio>
#include <string>

#include <sys/wait.h>

namespace limbus {

struct RunResult {
  int exit_status = -1;
  std::string output;  // stdout and stderr together
};

// Renders run with DISPLAY unset. Under the sanitizers, leak checking is off
// for them: Mesa's software GL driver, which VTK's X window dlopens, leaks
// 112 bytes at exit and is unloaded, so LeakSanitizer cannot even name it.
// `prefix` goes before the program (for example "timeout 60"); `exe` is
// the program (a copy of it, say), the build's limbus by default.
inline RunResult RunLimbus(const std::string& args, bool without_display = false, const std::string& env = "",
                           const std::string& prefix = "", const std::string& exe = LIMBUS_EXE) {
#ifdef LIMBUS_SANITIZE_BUILD
  const char* render_env = "env -u DISPLAY ASAN_OPTIONS=detect_leaks=0 ";
#else
  const char* render_env = "env -u DISPLAY ";
#endif
  const std::string cmd = std::string(without_display ? render_env : "") + (env.empty() ? "" : "env " + env + " ") +
                          (prefix.empty() ? "" : prefix + " ") + exe + " " + args + " 2>&1";
  RunResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// A disk scenario of a square frame camera at GEO (10 E) looking at the
// Earth: `size_px` square, focal length `focal_px`, principal point at the
// centre; `extra` adds top-level fields (e.g. "\"truth\": {...}").
inline std::string FrameScenarioJson(int size_px, double focal_px, const std::string& extra) {
  const std::string c = std::to_string((size_px - 1) / 2.0);
  return R"({"format": "limbus-disk-scenario", "version": 1,
    "metadata": {"format": "limbus-image-metadata", "version": 1,
      "image": {"width_px": )" +
         std::to_string(size_px) + R"(, "height_px": )" + std::to_string(size_px) +
         R"(, "band": "infrared", "utc": "2024-03-20T12:00:00Z"},
      "sensor": {"model": "frame", "focal_length_px": )" +
         std::to_string(focal_px) + R"(, "principal_point_px": [)" + c + ", " + c + R"(]},
      "satellite": {"subsatellite_lon_deg": 10, "distance_m": 42164000}})" +
         (extra.empty() ? "" : ",\n    " + extra) + "}";
}

}  // namespace limbus
