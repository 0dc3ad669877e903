#include "world/sensors/proximity.hpp"
