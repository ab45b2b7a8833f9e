#pragma once
// Scratch memory for the forward pass: 64-byte aligned, grows on demand, never shrinks (reused across calls).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>

namespace artvs {

class ComputeBuffer {
 public:
  void* reserve(size_t bytes) {
    if (bytes > capacity_) {
      const size_t rounded = (bytes + 63) / 64 * 64;
      void* p = std::aligned_alloc(64, rounded);
      if (!p) throw std::bad_alloc();
      data_.reset(p);
      capacity_ = rounded;
    }
    return data_.get();
  }
  template <typename T>
  T* as(size_t count) {
    return static_cast<T*>(reserve(count * sizeof(T)));
  }
  size_t capacity() const { return capacity_; }
  void release() {
    data_.reset();
    capacity_ = 0;
  }

 private:
  struct Free {
    void operator()(void* p) const { std::free(p); }
  };
  std::unique_ptr<void, Free> data_;
  size_t capacity_ = 0;
};

}  // namespace artvs
