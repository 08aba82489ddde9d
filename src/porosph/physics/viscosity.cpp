#include "porosph/physics/viscosity.hpp"
