#include "world/models/foot_bot_drive.hpp"
