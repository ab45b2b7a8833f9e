#include "cdr.h"

#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstring>

namespace artvs::dds {

namespace {
constexpr uint32_t kXcdr1 = 1;  // CDR_ENC_VERSION_1: ROS 2's plain CDR
}

std::vector<uint8_t> serialize(const void* sample, const dds_topic_descriptor_t& type) {
  dds_ostreamLE_t os;
  dds_ostreamLE_init(&os, 0, kXcdr1);
  dds_stream_writeLE(&os, static_cast<const char*>(sample), type.m_ops);
  static constexpr uint8_t kHeader[4] = {0x00, 0x01, 0x00, 0x00};  // CDR_LE, no options
  std::vector<uint8_t> out(kHeader, kHeader + 4);
  out.resize(4 + os.x.m_index);
  if (os.x.m_index > 0) std::memcpy(out.data() + 4, os.x.m_buffer, os.x.m_index);
  dds_ostreamLE_fini(&os);
  return out;
}

std::shared_ptr<void> deserialize(const uint8_t* bytes, size_t size, const dds_topic_descriptor_t& type) {
  // CDR_BE (00 00) or CDR_LE (00 01); no other encapsulation is ROS 2's.
  if (size < 4 || size > UINT32_MAX || bytes[0] != 0 || bytes[1] > 1) return nullptr;
  const bool bswap = (bytes[1] == 0) != (DDSRT_ENDIAN == DDSRT_BIG_ENDIAN);
  if (size == 4) return nullptr;  // every ROS 2 type has at least one byte (empty structs a dummy one)
  std::vector<char> body(bytes + 4, bytes + size);
  uint32_t off = 0;
  if (dds_stream_normalize_data(body.data(), &off, static_cast<uint32_t>(body.size()), bswap, kXcdr1, type.m_ops) ==
      nullptr)
    return nullptr;
  dds_istream_t is;
  dds_istream_init(&is, static_cast<uint32_t>(body.size()), body.data(), kXcdr1);
  void* sample = dds_alloc(type.m_size);
  dds_stream_read(&is, static_cast<char*>(sample), type.m_ops);
  dds_istream_fini(&is);
  const dds_topic_descriptor_t* t = &type;
  return std::shared_ptr<void>(sample, [t](void* s) { dds_sample_free(s, t, DDS_FREE_ALL); });
}

}  // namespace artvs::dds
