#include "world/models/eye_bot_airframe.hpp"
