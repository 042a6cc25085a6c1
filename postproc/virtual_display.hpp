#pragma once
// An X display for VTK's OpenGL renderer, which segfaults without one (VTK 9.1, Debian 12).

namespace hpmseis::postproc {

/// An X display for VTK's renderer for the lifetime of the object: the current $DISPLAY if
/// it opens, else a private Xvfb server (-displayfd) that is stopped in the destructor.
/// Throws InputError with what to install when neither is possible.
class VirtualDisplay {
 public:
  VirtualDisplay();
  ~VirtualDisplay();
  VirtualDisplay(const VirtualDisplay&) = delete;
  VirtualDisplay& operator=(const VirtualDisplay&) = delete;
  bool started_xvfb() const { return pid_ > 0; }

 private:
  int pid_ = -1;
};

}  // namespace hpmseis::postproc
