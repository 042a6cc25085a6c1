#include "solver/fdm/fdm_model.hpp"
