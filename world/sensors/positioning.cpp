#include "world/sensors/positioning.hpp"
