#pragma once
// NumPy .npy files (version 1.0/2.0, little-endian float32, C order): the exchange format of the fixtures and of
// `artvs extract`.
#include <string>
#include <vector>

namespace artvs {

struct NpyArray {
  std::vector<size_t> shape;
  std::vector<float> data;
};

// Reads a float32 array ('<f4', C order); anything else is an Error naming the file and the problem.
NpyArray readNpy(const std::string& path);

// Writes a float32 array in C order.
void writeNpy(const std::string& path, const std::vector<size_t>& shape, const float* data);

}  // namespace artvs
