#include "artvs/core/npy.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <numeric>
#include <sstream>

#include "artvs/core/error.h"

namespace artvs {

namespace {

std::string headerValue(const std::string& header, const std::string& key) {
  const auto k = header.find("'" + key + "'");
  if (k == std::string::npos) return {};
  auto p = header.find(':', k);
  if (p == std::string::npos) return {};
  ++p;
  while (p < header.size() && header[p] == ' ') ++p;
  if (p >= header.size()) return {};
  const char open = header[p];
  const char close = open == '(' ? ')' : open == '\'' ? '\'' : ',';
  const auto end = header.find(close, p + 1);
  if (end == std::string::npos) return {};
  return header.substr(p, end - p + 1);
}

}  // namespace

NpyArray readNpy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open .npy file: " + path);
  char magic[8];
  if (!in.read(magic, 8) || std::memcmp(magic, "\x93NUMPY", 6) != 0) throw Error("not a .npy file: " + path);
  uint32_t header_len = 0;
  if (magic[6] == 1) {
    uint8_t b[2];
    in.read(reinterpret_cast<char*>(b), 2);
    header_len = b[0] | (b[1] << 8);
  } else {
    uint8_t b[4];
    in.read(reinterpret_cast<char*>(b), 4);
    header_len = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<uint32_t>(b[3]) << 24);
  }
  if (!in || header_len > (1u << 20)) throw Error("corrupt .npy header: " + path);
  std::string header(header_len, '\0');
  if (!in.read(header.data(), header_len)) throw Error("truncated .npy header: " + path);
  if (headerValue(header, "descr") != "'<f4'") throw Error(".npy dtype is not float32 ('<f4'): " + path);
  if (headerValue(header, "fortran_order").rfind("False", 0) != 0) throw Error(".npy is Fortran-ordered: " + path);
  const std::string shape_str = headerValue(header, "shape");
  if (shape_str.empty()) throw Error(".npy has no shape: " + path);
  NpyArray a;
  std::stringstream ss(shape_str.substr(1, shape_str.size() - 2));
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.find_first_not_of(' ') == std::string::npos) continue;
    a.shape.push_back(static_cast<size_t>(std::stoull(item)));
  }
  const size_t n = std::accumulate(a.shape.begin(), a.shape.end(), size_t{1}, std::multiplies<>());
  a.data.resize(n);
  if (!in.read(reinterpret_cast<char*>(a.data.data()), static_cast<std::streamsize>(n * sizeof(float))))
    throw Error("truncated .npy data: " + path);
  return a;
}

void writeNpy(const std::string& path, const std::vector<size_t>& shape, const float* data) {
  std::string shape_str = "(";
  for (size_t i = 0; i < shape.size(); ++i)
    shape_str += std::to_string(shape[i]) + (shape.size() == 1 ? "," : i + 1 < shape.size() ? ", " : "");
  shape_str += ")";
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': " + shape_str + ", }";
  // Pad so that magic + length + header + newline is a multiple of 64 bytes.
  const size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error("cannot write .npy file: " + path);
  out.write("\x93NUMPY\x01\x00", 8);
  const uint16_t len = static_cast<uint16_t>(header.size());
  const char lb[2] = {static_cast<char>(len & 0xff), static_cast<char>(len >> 8)};
  out.write(lb, 2);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  const size_t n = std::accumulate(shape.begin(), shape.end(), size_t{1}, std::multiplies<>());
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n * sizeof(float)));
  if (!out) throw Error("failed writing .npy file: " + path);
}

}  // namespace artvs
