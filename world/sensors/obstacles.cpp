#include "world/sensors/obstacles.hpp"
