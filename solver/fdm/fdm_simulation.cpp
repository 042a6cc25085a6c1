#include "solver/fdm/fdm_simulation.hpp"
