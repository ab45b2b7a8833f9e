// Malformed safetensors files: each problem is an artvs::Error that names it (and the tensor), never a crash.
#include <gtest/gtest.h>

#include <cmath>

#include "artvs/core/error.h"
#include "artvs/engine/safetensors.h"
#include "checkpoint_writer.h"

namespace artvs {
namespace {

using test::RawTensor;

// Parses `bytes` and returns the error message ("" when it parsed).
std::string parseError(const std::string& bytes) {
  try {
    parseSafetensors(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "test.safetensors");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string twoTensorHeader(const std::string& a_offsets, const std::string& b_offsets) {
  return R"({"a":{"dtype":"F32","shape":[2],"data_offsets":)" + a_offsets +
         R"(},"b":{"dtype":"F32","shape":[2],"data_offsets":)" + b_offsets + "}}";
}

TEST(Safetensors, ReadsF32F16AndBf16) {
  RawTensor f32 = test::f32Tensor("w32", {2, 2});
  RawTensor f16{"w16", "F16", {3}, {0x00, 0x3c, 0x00, 0xc0, 0x01, 0x00}};  // 1, -2, smallest subnormal
  RawTensor bf16{"wbf", "BF16", {2}, {0x80, 0x3f, 0x40, 0xc0}};            // 1, -3
  const auto dir = test::freshTempDir("reads");
  test::writeFile(dir / "m.safetensors", test::safetensorsBytes({f32, f16, bf16}));
  const SafetensorsFile file((dir / "m.safetensors").string());
  ASSERT_EQ(file.tensors().size(), 3u);
  EXPECT_EQ(file.metadata().at("format"), "pt");
  EXPECT_EQ(file.tensors().at("w32").shape, (std::vector<int64_t>{2, 2}));
  const std::vector<float> h = file.readFloat("w16");
  EXPECT_EQ(h[0], 1.0f);
  EXPECT_EQ(h[1], -2.0f);
  EXPECT_EQ(h[2], std::ldexp(1.0f, -24));
  EXPECT_EQ(file.readFloat("wbf"), (std::vector<float>{1.0f, -3.0f}));
  EXPECT_EQ(file.readFloat("w32")[6 % 4], 0.5f * 3 / 7);
}

TEST(Safetensors, FileShorterThanTheLengthField) {
  const std::string msg = parseError("abc");
  EXPECT_NE(msg.find("too short"), std::string::npos) << msg;
}

TEST(Safetensors, HeaderLengthPastTheEnd) {
  std::string bytes = test::withHeader("{}", "");
  bytes[0] = 100;  // claims a 100-byte header in a 10-byte file
  const std::string msg = parseError(bytes);
  EXPECT_NE(msg.find("header length 100 runs past the end"), std::string::npos) << msg;
}

TEST(Safetensors, TruncatedFile) {
  std::string bytes = test::safetensorsBytes({test::f32Tensor("weight", {4, 4})});
  bytes.resize(bytes.size() - 10);  // the data area lost its last bytes
  const std::string msg = parseError(bytes);
  EXPECT_NE(msg.find("tensor 'weight'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
}

TEST(Safetensors, OffsetsOutOfRange) {
  const std::string msg = parseError(test::withHeader(twoTensorHeader("[0,8]", "[8,24]"), std::string(16, '\0')));
  EXPECT_NE(msg.find("tensor 'b'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("out of range of the data area (16 bytes)"), std::string::npos) << msg;
}

TEST(Safetensors, OverlappingOffsets) {
  const std::string msg = parseError(test::withHeader(twoTensorHeader("[0,8]", "[4,12]"), std::string(16, '\0')));
  EXPECT_NE(msg.find("overlap"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'a'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'b'"), std::string::npos) << msg;
}

TEST(Safetensors, OffsetsEndBeforeTheyBegin) {
  const std::string msg = parseError(test::withHeader(twoTensorHeader("[8,0]", "[8,16]"), std::string(16, '\0')));
  EXPECT_NE(msg.find("end before they begin"), std::string::npos) << msg;
}

TEST(Safetensors, UnknownDtype) {
  RawTensor t = test::f32Tensor("counts", {2});
  t.dtype = "U8";
  t.bytes.resize(2);
  const std::string msg = parseError(test::safetensorsBytes({t}));
  EXPECT_NE(msg.find("tensor 'counts'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown or unsupported dtype \"U8\""), std::string::npos) << msg;
}

// C-RADIOv3 checkpoints hold one I64 tensor (summary_idxs): 8 bytes an element, read as float.
TEST(Safetensors, ReadsI64) {
  RawTensor idx{"summary_idxs", "I64", {3}, std::vector<uint8_t>(24, 0)};
  idx.bytes[0] = 0;
  idx.bytes[8] = 1;
  idx.bytes[16] = 0xfe;  // -2 in two's complement
  for (int i = 17; i < 24; ++i) idx.bytes[static_cast<size_t>(i)] = 0xff;
  const auto dir = test::freshTempDir("i64");
  test::writeFile(dir / "m.safetensors", test::safetensorsBytes({idx}));
  const SafetensorsFile file((dir / "m.safetensors").string());
  EXPECT_EQ(file.tensors().at("summary_idxs").dtype, TensorDtype::I64);
  EXPECT_EQ(file.readFloat("summary_idxs"), (std::vector<float>{0.0f, 1.0f, -2.0f}));
  // An I64 tensor with 4 bytes an element is refused like any byte-count mismatch.
  idx.bytes.resize(12);
  EXPECT_NE(parseError(test::safetensorsBytes({idx})).find("does not match shape x dtype size"), std::string::npos);
}

TEST(Safetensors, ByteCountDoesNotMatchShape) {
  RawTensor t = test::f32Tensor("bias", {3});
  t.shape = {4};  // 16 bytes expected, 12 stored
  const std::string msg = parseError(test::safetensorsBytes({t}));
  EXPECT_NE(msg.find("tensor 'bias'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("byte count 12 does not match shape x dtype size (4 x 4)"), std::string::npos) << msg;
}

TEST(Safetensors, ShapeProductOverflow) {
  const std::string header = R"({"huge":{"dtype":"F32","shape":[4294967296,4294967296,16],"data_offsets":[0,4]}})";
  const std::string msg = parseError(test::withHeader(header, std::string(4, '\0')));
  EXPECT_NE(msg.find("does not match"), std::string::npos) << msg;
}

TEST(Safetensors, DuplicateTensorNames) {
  const std::string header =
      R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},"w":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})";
  const std::string msg = parseError(test::withHeader(header, std::string(8, '\0')));
  EXPECT_NE(msg.find("tensor 'w': appears more than once"), std::string::npos) << msg;
}

TEST(Safetensors, HeaderFieldsAreChecked) {
  EXPECT_NE(parseError(test::withHeader("{not json", "")).find("not valid JSON"), std::string::npos);
  EXPECT_NE(parseError(test::withHeader("[1, 2]", "")).find("not a JSON object"), std::string::npos);
  EXPECT_NE(parseError(test::withHeader(R"({"w":{"dtype":"F32","shape":[1]}})", "")).find("missing \"data_offsets\""),
            std::string::npos);
  EXPECT_NE(parseError(test::withHeader(R"({"w":{"dtype":"F32","shape":[-1],"data_offsets":[0,0]}})", ""))
                .find("not a non-negative integer"),
            std::string::npos);
  EXPECT_NE(parseError(test::withHeader(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0]}})", ""))
                .find("\"data_offsets\" is not an array of two integers"),
            std::string::npos);
  EXPECT_NE(parseError(test::withHeader(R"({"__metadata__":{"format":1}})", "")).find("__metadata__"),
            std::string::npos);
  EXPECT_EQ(parseError(test::withHeader(R"({"__metadata__":{"format":"pt"}})", "")), "");
}

TEST(Safetensors, MissingFileIsAnError) { EXPECT_THROW(SafetensorsFile("/nonexistent/model.safetensors"), Error); }

}  // namespace
}  // namespace artvs
