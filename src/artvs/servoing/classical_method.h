#pragma once
// SIFT-, ORB- and AKAZE-IBVS as ServoMethods. Classical methods skip rotation alignment (METHOD.md section 4).
#include "artvs/features/classical_matcher.h"
#include "artvs/servoing/servo_method.h"

namespace artvs {

class ClassicalMethod final : public ServoMethod {
 public:
  explicit ClassicalMethod(ClassicalKind kind, const ClassicalParams& params = {}) : matcher_(kind, params) {}
  std::string name() const override { return classicalKindName(matcher_.kind()); }
  void setDesired(const Frame& desired, uint64_t /*seed: deterministic*/) override {
    matcher_.setDesired(desired.image);
  }
  MethodStep match(const Frame& current) override;

 private:
  ClassicalMatcher matcher_;
};

}  // namespace artvs
