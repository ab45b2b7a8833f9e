#pragma once
// Helpers for tests that read ../shared (fixtures, paper texture): skip visibly where it is absent (a user's clone),
// fail when CI=true so that CI never passes by skipping.
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>

#include <gtest/gtest.h>

namespace artvs::test {

inline bool runningInCi() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

inline std::filesystem::path sharedDir() { return std::filesystem::path(ARTVS_SHARED_DIR); }

// `call` throws an artvs::Error (or another std::exception) whose message contains `text`.
inline void expectErrorMentioning(const std::function<void()>& call, const std::string& text) {
  try {
    call();
    ADD_FAILURE() << "no error; expected one mentioning '" << text << "'";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

}  // namespace artvs::test

// Resolves `rel` under shared/ into `var`; skips (or fails under CI=true) when it does not exist.
#define ARTVS_REQUIRE_SHARED(var, rel)                                                             \
  const std::filesystem::path var = ::artvs::test::sharedDir() / (rel);                            \
  if (!std::filesystem::exists(var)) {                                                             \
    if (::artvs::test::runningInCi()) FAIL() << "shared file missing under CI=true: " << var;      \
    GTEST_SKIP() << "shared/ not present (" << var << "): skipping; CI=true makes this a failure"; \
  }
