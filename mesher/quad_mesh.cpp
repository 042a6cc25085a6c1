#include "mesher/quad_mesh.hpp"
