#pragma once
// Reader for the safetensors checkpoint format (BACKBONES.md "Safetensors"): an 8-byte little-endian header length,
// a JSON header {name: {dtype, shape, data_offsets}, "__metadata__": {...}}, then the raw little-endian tensor data.
// Every header field is validated; a malformed file is an artvs::Error naming the file, the tensor and the problem.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace artvs {

// I64 holds index tensors (C-RADIOv3's summary_idxs); it reads as float like the others.
enum class TensorDtype { F32, F16, BF16, I64 };

const char* dtypeName(TensorDtype dtype);
size_t dtypeSize(TensorDtype dtype);

// One tensor of a parsed file: where its bytes lie (inside the mapped file) and how to read them.
struct TensorInfo {
  TensorDtype dtype = TensorDtype::F32;
  std::vector<int64_t> shape;
  size_t begin = 0, end = 0;       // data_offsets, relative to the start of the data area
  const uint8_t* bytes = nullptr;  // start of this tensor's data
  size_t elementCount() const;
};

// The validated table of contents of a safetensors buffer. `label` names the source in error messages.
struct SafetensorsIndex {
  std::map<std::string, TensorInfo> tensors;
  std::map<std::string, std::string> metadata;
};

// Parses and validates an in-memory safetensors file; the returned pointers refer into `data`.
SafetensorsIndex parseSafetensors(const uint8_t* data, size_t size, const std::string& label);

// A memory-mapped safetensors file (read-only, unmapped on destruction).
class SafetensorsFile {
 public:
  explicit SafetensorsFile(const std::string& path);
  ~SafetensorsFile();
  SafetensorsFile(const SafetensorsFile&) = delete;
  SafetensorsFile& operator=(const SafetensorsFile&) = delete;

  const std::string& path() const { return path_; }
  const std::map<std::string, TensorInfo>& tensors() const { return index_.tensors; }
  const std::map<std::string, std::string>& metadata() const { return index_.metadata; }
  // The tensor converted to float32 (an Error if absent).
  std::vector<float> readFloat(const std::string& name) const;

 private:
  std::string path_;
  void* map_ = nullptr;
  size_t size_ = 0;
  SafetensorsIndex index_;
};

// Converts `count` elements of a raw little-endian tensor to float32.
void convertToFloat(TensorDtype dtype, const uint8_t* bytes, size_t count, float* out);

}  // namespace artvs
