#include "artvs/servoing/servo_method.h"

namespace artvs {

const char* phaseName(Phase phase) { return phase == Phase::Tiled ? "tiled" : "coarse"; }

}  // namespace artvs
