#include "solver/common/point_sources.hpp"

namespace hpmseis::solver {

void apply_point_sources(const std::vector<PointSource>& sources,
                         const std::vector<NodalWeights>& coupling, double t, double half_dt,
                         bool kick, NodalState st, double& source_work) {
  for (std::size_t s = 0; s < sources.size(); ++s) {
    const PointSource& src = sources[s];
    const NodalWeights& c = coupling[s];
    const double amp = src.amplitude * src.wavelet.value(t);
    for (std::size_t q = 0; q < c.n; ++q) {
      const std::size_t k = c.nodes[q];
      if (src.type == SourceType::moment) {
        const Vec2 f = moment_nodal_force(src, c, q, t);
        const double dax = f.x * st.inv_mass[k], day = f.y * st.inv_mass[k];
        st.ax[k] += dax;
        st.ay[k] += day;
        if (kick) {
          st.vx[k] += half_dt * dax;
          st.vy[k] += half_dt * day;
        }
      } else if (src.type == SourceType::force) {
        // f_k = N_k F(t): acceleration N_k F / m_k, and its share of the closing half kick.
        const double dax = c.weights[q] * amp * src.direction.x * st.inv_mass[k];
        const double day = c.weights[q] * amp * src.direction.y * st.inv_mass[k];
        st.ax[k] += dax;
        st.ay[k] += day;
        if (kick) {
          st.vx[k] += half_dt * dax;
          st.vy[k] += half_dt * day;
        }
      }
    }
  }
  if (kick) inject_velocity_sources(sources, coupling, t, st, source_work);
}

void add_source_accelerations(const std::vector<PointSource>& sources,
                              const std::vector<NodalWeights>& coupling, double t, double scale,
                              double* ax, double* ay, const double* inv_mass) {
  for (std::size_t s = 0; s < sources.size(); ++s) {
    const PointSource& src = sources[s];
    const NodalWeights& c = coupling[s];
    if (src.type == SourceType::velocity) continue;
    const double amp = scale * src.amplitude * src.wavelet.value(t);
    for (std::size_t q = 0; q < c.n; ++q) {
      const std::size_t k = c.nodes[q];
      if (src.type == SourceType::moment) {
        const Vec2 f = moment_nodal_force(src, c, q, t);
        ax[k] += scale * f.x * inv_mass[k];
        ay[k] += scale * f.y * inv_mass[k];
      } else {
        ax[k] += c.weights[q] * amp * src.direction.x * inv_mass[k];
        ay[k] += c.weights[q] * amp * src.direction.y * inv_mass[k];
      }
    }
  }
}

void inject_velocity_sources(const std::vector<PointSource>& sources,
                             const std::vector<NodalWeights>& coupling, double t, NodalState st,
                             double& source_work) {
  for (std::size_t s = 0; s < sources.size(); ++s) {
    const PointSource& src = sources[s];
    if (src.type != SourceType::velocity) continue;
    const NodalWeights& c = coupling[s];
    const double amp = src.amplitude * src.wavelet.value(t);
    for (std::size_t q = 0; q < c.n; ++q) {
      const std::size_t k = c.nodes[q];
      const double dvx = c.weights[q] * amp * src.direction.x;
      const double dvy = c.weights[q] * amp * src.direction.y;
      const double m = 1.0 / st.inv_mass[k];
      source_work += m * (st.vx[k] * dvx + st.vy[k] * dvy + 0.5 * (dvx * dvx + dvy * dvy));
      st.vx[k] += dvx;
      st.vy[k] += dvy;
    }
  }
}

double point_source_power(const std::vector<PointSource>& sources,
                          const std::vector<NodalWeights>& coupling, double t, const double* vx,
                          const double* vy) {
  double p = 0.0;
  for (std::size_t s = 0; s < sources.size(); ++s) {
    const PointSource& src = sources[s];
    if (src.type == SourceType::moment) {
      const NodalWeights& c = coupling[s];
      for (std::size_t q = 0; q < c.n; ++q) {
        const Vec2 f = moment_nodal_force(src, c, q, t);
        p += f.x * vx[c.nodes[q]] + f.y * vy[c.nodes[q]];
      }
      continue;
    }
    if (src.type != SourceType::force) continue;
    const double amp = src.amplitude * src.wavelet.value(t);
    p += amp * (src.direction.x * coupling[s].interpolate(vx) +
                src.direction.y * coupling[s].interpolate(vy));
  }
  return p;
}

}  // namespace hpmseis::solver
