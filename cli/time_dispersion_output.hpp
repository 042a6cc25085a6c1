#pragma once
// output.remove_time_dispersion: at the end of a completed run, every seismogram CSV is read
// back and written again without Stormer-Verlet's time dispersion as NAME.tdc.csv
// (postproc/time_dispersion; docs/postproc.md).
#include <string>
#include <vector>

#include "postproc/seismogram_csv.hpp"
#include "postproc/time_dispersion.hpp"
#include "solver/common/simulation.hpp"

namespace hpmseis::app {

/// The sources' common time function as the solvers apply it (the scene checked that they
/// share one): the wavelet from t = 0 on, zero below 1e-17 of its peak outside its support.
postproc::SourceTimeFunction source_time_function(const std::vector<solver::PointSource>& sources);

struct TimeDispersionOutput {
  std::size_t files = 0;
  std::string description;  ///< TimeDispersionFilter::describe()
  double band_hz = 0.0, taper_start_hz = 0.0;
  bool clipped = false;
};

/// Reads `seismogram_dir`/NAME.csv for every receiver of `infos` (all with the run's samples
/// t_k = k sample_every dt), corrects every column (vx, vy as velocities, the others as
/// displacement-like) and writes NAME.tdc.csv with the same header plus a note. Throws
/// RuntimeFailure if a file cannot be read back as the run wrote it.
TimeDispersionOutput write_time_dispersion_removed(const std::string& seismogram_dir,
                                                   const std::vector<postproc::SeismogramInfo>& infos,
                                                   const std::vector<solver::PointSource>& sources,
                                                   double dt, int sample_every);

}  // namespace hpmseis::app
