#pragma once
// gmsh keeps global state (one model at a time), so every use of the gmsh API in hpmseis (the
// domain reader and the mesher) goes through one GmshSession: it holds a process-wide lock,
// initialises gmsh silent and single-threaded (deterministic meshes) and finalises it on
// destruction, also when the work in between throws.
#include <mutex>
#include <string>

namespace hpmseis::geometry {

class GmshSession {
 public:
  GmshSession();
  ~GmshSession();
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;

 private:
  std::unique_lock<std::mutex> lock_;
};

/// Throws InputError unless the .geo script at `file` is self-contained and harmless: no
/// SystemCall, Exit, Include, Merge, OnelabRun, Sleep, Save, Printf > file, ... (comments and
/// strings are ignored).
void check_geo_script(const std::string& file);

/// Reads the .geo script once in a child process: gmsh 4.8's parser dies on some input (a
/// SIGFPE on an integer '%' by zero, found by fuzzing) that no check of the text can rule out,
/// because the operands are expressions. A child that dies or exits becomes one InputError;
/// the caller then reads the script in this process.
void probe_geo_script(const std::string& file);

}  // namespace hpmseis::geometry
