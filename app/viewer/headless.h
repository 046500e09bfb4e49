// Headless rendering support. Debian 12's VTK 9.1 is built for X only and
// calls abort() when it cannot open a display, so the app checks first:
// with a working $DISPLAY it uses it; otherwise it starts a private Xvfb for
// the run (and stops it at exit, or when limbus dies: the server gets
// SIGKILL from the kernel when its parent goes); without Xvfb it fails with a
// message that says how to run headless. Never an abort.
#pragma once

#include <string>

#include <sys/types.h>

namespace limbus::app {

enum class DisplayUse { kOffscreen, kWindow };

class DisplayGuard {
 public:
  // kOffscreen: the display of $DISPLAY, else a private Xvfb for the run
  // (std::runtime_error with instructions when neither can be had). kWindow:
  // a window a person can see needs a real display: InputError saying how to
  // render headless instead (a window on a private Xvfb would wait forever).
  explicit DisplayGuard(DisplayUse use);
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
