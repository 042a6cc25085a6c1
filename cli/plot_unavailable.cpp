// hpmseis plot in a build without VTK: one clear error.
#include "cli/commands.hpp"
#include "core/error.hpp"

namespace hpmseis::app {

int plot_command(const PlotOptions&) {
  throw InputError("hpmseis plot renders through VTK, and this build has none; rebuild with "
                   "-DHPMSEIS_WITH_VTK=ON (Debian: apt-get install libvtk9-dev)");
}

}  // namespace hpmseis::app
