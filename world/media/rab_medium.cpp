#include "world/media/rab_medium.hpp"
