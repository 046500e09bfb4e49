// Headless rendering support. Debian 12's VTK 9.1 is built for X only and
// calls abort() when it cannot open a display, so the app checks first:
// with a working $DISPLAY it uses it; otherwise it starts a private Xvfb for
// the run (and stops it at exit); without Xvfb it fails with a message that
// says how to run headless. Never an abort.
#pragma once

#include <string>

#include <sys/types.h>

namespace limbus::app {

class DisplayGuard {
 public:
  // Throws std::runtime_error with instructions when no display can be had.
  DisplayGuard();
  ~DisplayGuard();
  DisplayGuard(const DisplayGuard&) = delete;
  DisplayGuard& operator=(const DisplayGuard&) = delete;

  bool started_xvfb() const { return xvfb_pid_ > 0; }
  const std::string& display() const { return display_; }

 private:
  pid_t xvfb_pid_ = -1;
  std::string display_;
};

// True when $DISPLAY names an X server that accepts a connection.
bool DisplayWorks();

}  // namespace limbus::app
