#include "artvs/simulation/clock.h"

#include <cmath>
#include <cstdio>

#include "artvs/core/error.h"

namespace artvs {

SimClock SimClock::parse(const std::string& text) {
  SimClock c;
  if (text == "fixed") return c;
  if (text == "wall") {
    c.mode = Mode::Wall;
    return c;
  }
  if (text.rfind("fps:", 0) == 0) {
    char* end = nullptr;
    const double f = std::strtod(text.c_str() + 4, &end);
    if (end && *end == '\0' && std::isfinite(f) && f > 0) {
      c.mode = Mode::Fps;
      c.fps = f;
      return c;
    }
  }
  throw Error("invalid clock '" + text + "' (expected fixed, wall or fps:F with F > 0)");
}

std::string SimClock::toString() const {
  if (mode == Mode::Fixed) return "fixed";
  if (mode == Mode::Wall) return "wall";
  char buf[32];
  std::snprintf(buf, sizeof buf, "fps:%g", fps);
  return buf;
}

}  // namespace artvs
