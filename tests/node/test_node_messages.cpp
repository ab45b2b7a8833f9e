// Image messages from a peer: the buffer is input. Rows that cv::Mat cannot view in place (a step or an address that
// is not a multiple of the element size) are copied with their values intact; sizes the buffer cannot hold are errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "artvs/core/error.h"
#include "artvs/node/node_messages.h"

namespace artvs::node {
namespace {

ImageMessage message(const std::vector<uint8_t>& bytes, size_t offset, uint32_t w, uint32_t h, uint32_t step,
                     const char* encoding) {
  ImageMessage m;
  m.width = w;
  m.height = h;
  m.step = step;
  m.encoding = encoding;
  m.data = bytes.data() + offset;
  m.size = bytes.size() - offset;
  return m;
}

TEST(NodeMessages, DepthRowsWithAnOddStepAreCopiedWithTheirValues) {
  const uint32_t w = 3, h = 2, step = 2 * w + 1;  // 16UC1 rows of 7 bytes: no cv::Mat can view them
  std::vector<uint8_t> bytes(step * h, 0xee);
  for (uint32_t r = 0; r < h; ++r)
    for (uint32_t c = 0; c < w; ++c) {
      const uint16_t mm = static_cast<uint16_t>(1000 + 100 * r + c);
      std::memcpy(bytes.data() + r * step + 2 * c, &mm, 2);
    }
  const cv::Mat depth = depthImage(message(bytes, 0, w, h, step, "16UC1"));
  ASSERT_EQ(depth.size(), cv::Size(3, 2));
  EXPECT_FLOAT_EQ(depth.at<float>(1, 2), 1.102f);
  EXPECT_FLOAT_EQ(depth.at<float>(0, 0), 1.0f);
}

TEST(NodeMessages, FloatDepthAtAnUnalignedAddressIsCopiedWithItsValues) {
  const uint32_t w = 2, h = 2, step = 4 * w;
  std::vector<uint8_t> bytes(1 + step * h);
  const float values[4] = {0.5f, NAN, 1.25f, 2.0f};
  std::memcpy(bytes.data() + 1, values, sizeof values);
  const cv::Mat depth = depthImage(message(bytes, 1, w, h, step, "32FC1"));
  EXPECT_FLOAT_EQ(depth.at<float>(0, 0), 0.5f);
  EXPECT_TRUE(std::isnan(depth.at<float>(0, 1)));
  EXPECT_FLOAT_EQ(depth.at<float>(1, 0), 1.25f);
}

TEST(NodeMessages, AStepShorterThanARowOrTooFewBytesAreErrors) {
  std::vector<uint8_t> bytes(64);
  EXPECT_THROW(depthImage(message(bytes, 0, 8, 2, 15, "16UC1")), Error);    // a row needs 16 bytes
  EXPECT_THROW(depthImage(message(bytes, 0, 8, 5, 16, "16UC1")), Error);    // 5 rows of 16 > 64 bytes
  EXPECT_THROW(colourImage(message(bytes, 0, 4, 2, 12, "yuv422")), Error);  // no such colour encoding
  EXPECT_NO_THROW(colourImage(message(bytes, 0, 4, 2, 13, "bgr8")));        // 8-bit rows view at any step
}

}  // namespace
}  // namespace artvs::node
