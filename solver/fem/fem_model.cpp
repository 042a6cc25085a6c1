#include "solver/fem/fem_model.hpp"
