#include "postproc/virtual_display.hpp"

#include <X11/Xlib.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/error.hpp"

namespace fs = std::filesystem;

namespace hpmseis::postproc {
namespace {

bool display_opens(const char* name) {
  Display* d = XOpenDisplay(name);
  if (!d) return false;
  XCloseDisplay(d);
  return true;
}

std::string find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string all = path ? path : "/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= all.size()) {
    const std::size_t end = std::min(all.find(':', start), all.size());
    const fs::path candidate = fs::path(all.substr(start, end - start)) / program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
    start = end + 1;
  }
  return "";
}

}  // namespace

VirtualDisplay::VirtualDisplay() {
  if (const char* current = std::getenv("DISPLAY"); current && *current && display_opens(current))
    return;
  const std::string xvfb = find_on_path("Xvfb");
  if (xvfb.empty())
    throw InputError("plots are rendered by VTK, which needs an X display: there is none (DISPLAY is "
                     "unset or does not open) and Xvfb is not installed; install it with "
                     "'apt-get install xvfb', or run under a desktop session");
  int fds[2];
  if (::pipe(fds) != 0) throw RuntimeFailure("cannot start Xvfb: pipe() failed");
  const pid_t pid = ::fork();
  if (pid < 0) throw RuntimeFailure("cannot start Xvfb: fork() failed");
  if (pid == 0) {
    ::close(fds[0]);
    const int null = ::open("/dev/null", O_RDWR);
    if (null >= 0) {
      ::dup2(null, 0);
      ::dup2(null, 1);
      ::dup2(null, 2);
    }
    const std::string fd = std::to_string(fds[1]);
    // -displayfd: Xvfb picks a free display number and writes it to the pipe when ready.
    // -noreset: VTK connects more than once; a server that resets when its last client
    // leaves can drop the next connection (seen with pvbatch under load).
    ::execl(xvfb.c_str(), "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "1920x1200x24",
            "-nolisten", "tcp", "-noreset", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(fds[1]);
  pid_ = pid;
  std::string number;
  char c = 0;
  while (::read(fds[0], &c, 1) == 1 && c != '\n') number += c;
  ::close(fds[0]);
  if (number.empty()) {
    ::kill(pid_, SIGTERM);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
    throw RuntimeFailure("Xvfb (" + xvfb + ") did not start; run 'Xvfb :99' by hand to see why");
  }
  const std::string name = ":" + number;
  ::setenv("DISPLAY", name.c_str(), 1);
  if (!display_opens(name.c_str())) {
    ::kill(pid_, SIGTERM);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
    throw RuntimeFailure("Xvfb started on display " + name + " but it does not open");
  }
}

VirtualDisplay::~VirtualDisplay() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGTERM);
  ::waitpid(pid_, nullptr, 0);
}

}  // namespace hpmseis::postproc
