#include "porosph/operators/sph_operators.hpp"
