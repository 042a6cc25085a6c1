#include "solver/fem/fem_simulation.hpp"
