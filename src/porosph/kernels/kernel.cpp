#include "porosph/kernels/kernel.hpp"
