#include "artvs/engine/safetensors.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>
#include <set>

#include <nlohmann/json.hpp>

#include "artvs/core/error.h"

namespace artvs {

namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& label, const std::string& what) { throw Error(label + ": " + what); }
[[noreturn]] void failTensor(const std::string& label, const std::string& name, const std::string& what) {
  throw Error(label + ": tensor '" + name + "': " + what);
}

TensorDtype parseDtype(const std::string& label, const std::string& name, const json& value) {
  if (!value.is_string()) failTensor(label, name, "\"dtype\" is not a string");
  const std::string s = value.get<std::string>();
  if (s == "F32") return TensorDtype::F32;
  if (s == "F16") return TensorDtype::F16;
  if (s == "BF16") return TensorDtype::BF16;
  if (s == "I64") return TensorDtype::I64;
  failTensor(label, name, "unknown or unsupported dtype \"" + s + "\" (supported: F32, F16, BF16, I64)");
}

uint64_t parseUnsigned(const std::string& label, const std::string& name, const char* field, const json& v) {
  if (!v.is_number_unsigned()) {
    if (v.is_number_integer() && v.get<int64_t>() >= 0) return v.get<uint64_t>();
    failTensor(label, name, std::string("\"") + field + "\" holds a value that is not a non-negative integer");
  }
  return v.get<uint64_t>();
}

float halfToFloat(uint16_t h) {
  const uint32_t sign = static_cast<uint32_t>(h & 0x8000u) << 16;
  const uint32_t exponent = (h >> 10) & 0x1fu;
  uint32_t mantissa = h & 0x3ffu;
  uint32_t bits = 0;
  if (exponent == 0) {
    if (mantissa == 0) {
      bits = sign;
    } else {  // subnormal: normalise
      int e = -1;
      do {
        ++e;
        mantissa <<= 1;
      } while ((mantissa & 0x400u) == 0);
      bits = sign | (static_cast<uint32_t>(127 - 15 - e) << 23) | ((mantissa & 0x3ffu) << 13);
    }
  } else if (exponent == 31) {
    bits = sign | 0x7f800000u | (mantissa << 13);
  } else {
    bits = sign | ((exponent + 127 - 15) << 23) | (mantissa << 13);
  }
  return std::bit_cast<float>(bits);
}

}  // namespace

const char* dtypeName(TensorDtype dtype) {
  switch (dtype) {
    case TensorDtype::F32: return "F32";
    case TensorDtype::F16: return "F16";
    case TensorDtype::BF16: return "BF16";
    case TensorDtype::I64: return "I64";
  }
  return "?";
}

size_t dtypeSize(TensorDtype dtype) {
  switch (dtype) {
    case TensorDtype::F32: return 4;
    case TensorDtype::I64: return 8;
    case TensorDtype::F16:
    case TensorDtype::BF16: return 2;
  }
  return 0;
}

size_t TensorInfo::elementCount() const {
  size_t n = 1;
  for (const int64_t d : shape) n *= static_cast<size_t>(d);
  return n;
}

void convertToFloat(TensorDtype dtype, const uint8_t* bytes, size_t count, float* out) {
  // The data area need not be aligned, so every element is read through memcpy (little-endian host assumed).
  switch (dtype) {
    case TensorDtype::F32: std::memcpy(out, bytes, count * 4); break;
    case TensorDtype::F16:
      for (size_t i = 0; i < count; ++i) {
        uint16_t h;
        std::memcpy(&h, bytes + 2 * i, 2);
        out[i] = halfToFloat(h);
      }
      break;
    case TensorDtype::BF16:
      for (size_t i = 0; i < count; ++i) {
        uint16_t b;
        std::memcpy(&b, bytes + 2 * i, 2);
        out[i] = std::bit_cast<float>(static_cast<uint32_t>(b) << 16);
      }
      break;
    case TensorDtype::I64:
      for (size_t i = 0; i < count; ++i) {
        int64_t v;
        std::memcpy(&v, bytes + 8 * i, 8);
        out[i] = static_cast<float>(v);
      }
      break;
  }
}

SafetensorsIndex parseSafetensors(const uint8_t* data, size_t size, const std::string& label) {
  if (size < 8) fail(label, "file is " + std::to_string(size) + " bytes, too short for the 8-byte header length");
  uint64_t header_len = 0;
  for (int i = 7; i >= 0; --i) header_len = (header_len << 8) | data[i];
  if (header_len > size - 8)
    fail(label, "header length " + std::to_string(header_len) + " runs past the end of the file (" +
                    std::to_string(size) + " bytes): truncated or not a safetensors file");
  if (header_len < 2) fail(label, "header length " + std::to_string(header_len) + " is too small for a JSON object");
  const char* text = reinterpret_cast<const char*>(data + 8);

  // nlohmann::json keeps the last of duplicated keys silently, so duplicates are caught while parsing.
  std::set<std::string> top_keys;
  std::string duplicate;
  json::parser_callback_t check_duplicates = [&](int depth, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::key && depth == 1 && parsed.is_string()) {
      const std::string key = parsed.get<std::string>();
      if (!top_keys.insert(key).second && duplicate.empty()) duplicate = key;
    }
    return true;
  };
  json header = json::parse(text, text + header_len, check_duplicates, /*allow_exceptions=*/false);
  if (header.is_discarded()) fail(label, "header is not valid JSON");
  if (!duplicate.empty()) failTensor(label, duplicate, "appears more than once in the header");
  if (!header.is_object()) fail(label, "header is not a JSON object");

  SafetensorsIndex index;
  const size_t data_size = size - 8 - header_len;
  const uint8_t* data_area = data + 8 + header_len;
  for (const auto& [name, entry] : header.items()) {
    if (name == "__metadata__") {
      if (!entry.is_object()) fail(label, "\"__metadata__\" is not an object");
      for (const auto& [key, value] : entry.items()) {
        if (!value.is_string()) fail(label, "\"__metadata__\" value of '" + key + "' is not a string");
        index.metadata[key] = value.get<std::string>();
      }
      continue;
    }
    if (!entry.is_object()) failTensor(label, name, "header entry is not an object");
    for (const char* field : {"dtype", "shape", "data_offsets"})
      if (!entry.contains(field)) failTensor(label, name, std::string("missing \"") + field + "\"");
    for (const auto& [field, unused] : entry.items()) {
      (void)unused;
      if (field != "dtype" && field != "shape" && field != "data_offsets")
        failTensor(label, name, "unexpected field \"" + field + "\"");
    }
    TensorInfo info;
    info.dtype = parseDtype(label, name, entry["dtype"]);
    const json& shape = entry["shape"];
    if (!shape.is_array()) failTensor(label, name, "\"shape\" is not an array");
    uint64_t count = 1;
    bool overflow = false;
    for (const json& d : shape) {
      const uint64_t dim = parseUnsigned(label, name, "shape", d);
      if (dim > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) overflow = true;
      info.shape.push_back(static_cast<int64_t>(dim));
      if (dim != 0 && count > std::numeric_limits<uint64_t>::max() / dim) overflow = true;
      count *= dim;
    }
    const json& offsets = entry["data_offsets"];
    if (!offsets.is_array() || offsets.size() != 2)
      failTensor(label, name, "\"data_offsets\" is not an array of two integers");
    const uint64_t begin = parseUnsigned(label, name, "data_offsets", offsets[0]);
    const uint64_t end = parseUnsigned(label, name, "data_offsets", offsets[1]);
    if (begin > end)
      failTensor(label, name,
                 "data_offsets [" + std::to_string(begin) + ", " + std::to_string(end) + ") end before they begin");
    if (end > data_size)
      failTensor(label, name,
                 "data_offsets [" + std::to_string(begin) + ", " + std::to_string(end) +
                     ") are out of range of the data area (" + std::to_string(data_size) + " bytes)");
    const uint64_t elem = dtypeSize(info.dtype);
    if (overflow || count > std::numeric_limits<uint64_t>::max() / elem || count * elem != end - begin)
      failTensor(label, name,
                 "byte count " + std::to_string(end - begin) + " does not match shape x dtype size (" +
                     (overflow ? std::string("overflow") : std::to_string(count) + " x " + std::to_string(elem)) + ")");
    info.begin = begin;
    info.end = end;
    info.bytes = data_area + begin;
    index.tensors.emplace(name, std::move(info));
  }

  // Tensors must not share bytes: sort by start and compare neighbours (empty tensors occupy nothing).
  std::vector<std::pair<const std::string*, const TensorInfo*>> by_start;
  for (const auto& [name, info] : index.tensors)
    if (info.end > info.begin) by_start.emplace_back(&name, &info);
  std::sort(by_start.begin(), by_start.end(),
            [](const auto& a, const auto& b) { return a.second->begin < b.second->begin; });
  for (size_t i = 1; i < by_start.size(); ++i)
    if (by_start[i].second->begin < by_start[i - 1].second->end)
      failTensor(label, *by_start[i].first, "data_offsets overlap those of tensor '" + *by_start[i - 1].first + "'");
  return index;
}

SafetensorsFile::SafetensorsFile(const std::string& path) : path_(path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error("cannot open checkpoint file: " + path + " (" + std::strerror(errno) + ")");
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw Error("not a regular file: " + path);
  }
  size_ = static_cast<size_t>(st.st_size);
  if (size_ > 0) {
    map_ = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
    if (map_ == MAP_FAILED) {
      map_ = nullptr;
      ::close(fd);
      throw Error("cannot mmap checkpoint file: " + path);
    }
  }
  ::close(fd);
  try {
    index_ = parseSafetensors(static_cast<const uint8_t*>(map_), size_, path);
  } catch (...) {
    if (map_) ::munmap(map_, size_);
    map_ = nullptr;
    throw;
  }
}

SafetensorsFile::~SafetensorsFile() {
  if (map_) ::munmap(map_, size_);
}

std::vector<float> SafetensorsFile::readFloat(const std::string& name) const {
  const auto it = index_.tensors.find(name);
  if (it == index_.tensors.end()) throw Error(path_ + ": tensor '" + name + "' is missing");
  std::vector<float> out(it->second.elementCount());
  convertToFloat(it->second.dtype, it->second.bytes, out.size(), out.data());
  return out;
}

}  // namespace artvs
