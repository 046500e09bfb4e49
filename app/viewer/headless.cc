#include "viewer/headless.h"

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <X11/Xlib.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "limbus/common/errors.h"

namespace limbus::app {
namespace {

int IgnoreXErrors(Display*, XErrorEvent*) { return 0; }

std::string FindOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "/usr/bin:/bin";
  size_t start = 0;
  while (start <= p.size()) {
    const size_t end = p.find(':', start);
    const std::string dir = p.substr(start, end == std::string::npos ? std::string::npos : end - start);
    const std::filesystem::path candidate = std::filesystem::path(dir.empty() ? "." : dir) / name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return {};
}

}  // namespace

bool DisplayWorks() {
  const char* d = std::getenv("DISPLAY");
  if (!d || !*d) return false;
  XSetErrorHandler(IgnoreXErrors);
  Display* dpy = XOpenDisplay(d);
  if (!dpy) return false;
  XCloseDisplay(dpy);
  return true;
}

DisplayGuard::DisplayGuard(DisplayUse use) {
  if (DisplayWorks()) {
    display_ = std::getenv("DISPLAY");
    return;
  }
  if (use == DisplayUse::kWindow)
    throw InputError(
        "a window needs an X display, and $DISPLAY is unset or does not answer: render headless with "
        "--screenshot FILE.png instead (limbus starts its own Xvfb for that)");
  const std::string xvfb = FindOnPath("Xvfb");
  if (xvfb.empty()) {
    throw std::runtime_error(
        "no X display: $DISPLAY is unset or unreachable, and Xvfb is not installed. Debian's VTK renders through X "
        "only; install Xvfb (apt-get install xvfb) and limbus starts it by itself, or run under "
        "'xvfb-run -a -s \"-screen 0 1280x1024x24\" limbus ...'");
  }
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error("cannot start Xvfb: pipe() failed");
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("cannot start Xvfb: fork() failed");
  if (pid == 0) {
    // The server dies with limbus, however limbus ends (a crash included).
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() == 1) ::_exit(127);  // the parent is already gone
    ::close(fds[0]);
    const int devnull = ::open("/dev/null", O_RDWR);
    if (devnull >= 0) {
      ::dup2(devnull, STDIN_FILENO);
      ::dup2(devnull, STDOUT_FILENO);
      ::dup2(devnull, STDERR_FILENO);
    }
    const std::string fd = std::to_string(fds[1]);
    ::execl(xvfb.c_str(), "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "1280x1024x24", "-nolisten", "tcp",
            "-noreset", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(fds[1]);
  xvfb_pid_ = pid;
  // Xvfb writes its display number to the pipe once it accepts connections.
  std::string number;
  pollfd pfd{fds[0], POLLIN, 0};
  for (int waited_ms = 0; waited_ms < 10000;) {
    const int r = ::poll(&pfd, 1, 100);
    waited_ms += 100;
    if (r > 0) {
      char buf[32];
      const ssize_t n = ::read(fds[0], buf, sizeof buf);
      if (n <= 0) break;
      number.append(buf, static_cast<size_t>(n));
      if (number.find('\n') != std::string::npos) break;
    }
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      xvfb_pid_ = -1;
      break;
    }
  }
  ::close(fds[0]);
  while (!number.empty() && (number.back() == '\n' || number.back() == '\r')) number.pop_back();
  if (xvfb_pid_ < 0 || number.empty()) {
    if (xvfb_pid_ > 0) ::kill(xvfb_pid_, SIGTERM), ::waitpid(xvfb_pid_, nullptr, 0);
    xvfb_pid_ = -1;
    throw std::runtime_error("no X display, and Xvfb (" + xvfb + ") did not start; try 'xvfb-run -a limbus ...'");
  }
  display_ = ":" + number;
  ::setenv("DISPLAY", display_.c_str(), 1);
  if (!DisplayWorks()) {
    ::kill(xvfb_pid_, SIGTERM);
    ::waitpid(xvfb_pid_, nullptr, 0);
    xvfb_pid_ = -1;
    throw std::runtime_error("started Xvfb on " + display_ + " but cannot connect to it");
  }
}

DisplayGuard::~DisplayGuard() {
  if (xvfb_pid_ > 0) {
    ::kill(xvfb_pid_, SIGTERM);
    ::waitpid(xvfb_pid_, nullptr, 0);
  }
}

}  // namespace limbus::app
