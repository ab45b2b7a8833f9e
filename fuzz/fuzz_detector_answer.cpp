// libFuzzer target: the external detector protocol's answer lines (docs/detector-protocol.md), as
// ExternalDetector::parseAnswer reads them (src/artvs/roi/external_detector.cpp): JSON, ids, detections, boxes,
// scores and mask file names. Every bad line must be an artvs::Error, never a crash. The parser is a private member
// of the class: this file alone opens it (the header included with `private` as `public`; the layout and the
// symbols do not change), and one detector is started once, with a shell child that prints its ready line.
#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "artvs/core/error.h"
#include "artvs/roi/target_detector.h"
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wkeyword-macro"
#define private public
#include "artvs/roi/external_detector.h"
#undef private
#pragma clang diagnostic pop

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static std::unique_ptr<artvs::ExternalDetector> detector = [] {
    artvs::ExternalDetectorParams p;
    p.argv = {"/bin/sh", "-c", "echo '{\"ready\": true, \"name\": \"fuzz\"}'; exec cat >/dev/null"};
    p.stop_grace_s = 0.2;
    return std::make_unique<artvs::ExternalDetector>(p);
  }();
  const std::string line(reinterpret_cast<const char*>(data), size);
  try {
    volatile size_t n = detector->parseAnswer(line, 7, cv::Size(64, 48)).size();
    (void)n;
  } catch (const artvs::Error&) {
  }
  return 0;
}
