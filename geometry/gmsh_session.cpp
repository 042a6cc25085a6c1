#include "geometry/gmsh_session.hpp"

#include <gmsh.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <regex>

#include "core/error.hpp"
#include "core/format.hpp"

namespace hpmseis::geometry {
namespace {
std::mutex gmsh_mutex;
}  // namespace

GmshSession::GmshSession() : lock_(gmsh_mutex) {
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);     // silent (pitfall: it prints by default)
  gmsh::option::setNumber("General.Verbosity", 1);    // errors only, into the logger
  gmsh::option::setNumber("General.NumThreads", 1);   // deterministic meshes
  gmsh::option::setNumber("Mesh.MaxNumThreads2D", 1);
}

GmshSession::~GmshSession() { gmsh::finalize(); }

void probe_geo_script(const std::string& file) {
  std::fflush(nullptr);  // nothing buffered is written twice
  const pid_t pid = ::fork();
  if (pid < 0) return;  // no child: the script is read in this process only, as before
  if (pid == 0) {
    int status = 0;
    try {
      GmshSession session;
      gmsh::option::setNumber("General.AbortOnError", 0);
      gmsh::open(file);
    } catch (...) {
      status = 0;  // a reported error: the caller reads it again and says what it is
    }
    std::_Exit(status);  // no destructors or atexit handlers of the parent's state
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return;
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    throw InputError(strprintf(
        "%s: gmsh 4.8 crashes while reading this script (signal %d, %s)%s; fix the script",
        file.c_str(), sig, strsignal(sig),
        sig == SIGFPE ? ": an integer division or '%' by zero in an expression" : ""));
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) != 0)
    throw InputError(strprintf("%s: gmsh ends the program while reading this script (exit status "
                               "%d); fix the script",
                               file.c_str(), WEXITSTATUS(status)));
}

/// A .geo file is a gmsh script: refuse the commands that end the program, run others, wait or
/// touch files.
void check_geo_script(const std::string& file) {
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // gmsh reads a script line by line with fgets and strlen, so it skips the rest of a line
  // after a NUL byte: a quote there hides from gmsh but not from the scan below, which then
  // took code (Exit) for a string (found by fuzzing). A text script has no NUL.
  if (const std::size_t nul = text.find('\0'); nul != std::string::npos) {
    const auto line = std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(nul), '\n') + 1;
    throw InputError(strprintf("%s:%td: the .geo script contains a NUL byte; it is not a text "
                               "file (save it as plain text)",
                               file.c_str(), line));
  }
  // Drop comments and strings before looking for the command words.
  std::string code;
  for (std::size_t k = 0; k < text.size(); ++k) {
    if (text.compare(k, 2, "//") == 0) {
      while (k < text.size() && text[k] != '\n') ++k;
    } else if (text.compare(k, 2, "/*") == 0) {
      const std::size_t e = text.find("*/", k + 2);
      k = e == std::string::npos ? text.size() : e + 1;
    } else if (text[k] == '"') {
      const std::size_t e = text.find('"', k + 1);
      k = e == std::string::npos ? text.size() : e;
      code += ' ';
    } else {
      code += text[k];
    }
  }
  // Besides ending the program and running others, a script can wait (Sleep: a hang) and
  // write files (Save, CreateDir, Printf(...) > "file"): found by review when fuzzing.
  for (const char* word : {"SystemCall", "NonBlockingSystemCall", "Exit", "Abort", "OnelabRun",
                           "Include", "Merge", "MergeWithBoundingBox", "ShapeFromFile", "Shell",
                           "Sleep", "Save", "CreateDir", "DeleteFile", "RenameFile"}) {
    const std::regex re(std::string("\\b") + word + "\\b");
    if (std::regex_search(code, re))
      throw InputError(file + ": the .geo script uses '" + word +
                       "'; hpmseis reads self-contained models and does not run commands that "
                       "exit, wait, write or include files or start programs; remove it");
  }
  if (std::regex_search(code, std::regex("\\bPrintf\\s*\\([^;]*\\)\\s*>")))
    throw InputError(file + ": the .geo script redirects Printf into a file; hpmseis reads models "
                     "without writing files; remove the '> \"file\"' part");
}

}  // namespace hpmseis::geometry
