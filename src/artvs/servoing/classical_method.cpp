#include "artvs/servoing/classical_method.h"

namespace artvs {

MethodStep ClassicalMethod::match(const Frame& current) {
  MethodStep step;
  ClassicalTiming t;
  step.matches = matcher_.match(current.image, &t);
  step.detect_s = t.detect_s;
  step.match_s = t.match_s;
  step.candidates = t.candidates;
  return step;
}

}  // namespace artvs
