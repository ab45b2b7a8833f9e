#pragma once
// Samples <-> ROS 2 CDR bytes (XCDR1, little endian, with the 4-byte encapsulation header) through Cyclone's own
// serialiser, without a network: what a rosbag2 recording stores and what a peer sends. Decoding validates the bytes
// first (Cyclone's normaliser), so truncated samples, absurd sequence lengths and wrong types are refused.
#include <dds/dds.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace artvs::dds {

std::vector<uint8_t> serialize(const void* sample, const dds_topic_descriptor_t& type);

// A decoded sample, freed with the type's free op; null when the bytes are not a valid sample of `type`.
std::shared_ptr<void> deserialize(const uint8_t* bytes, size_t size, const dds_topic_descriptor_t& type);

template <typename T>
std::shared_ptr<const T> deserializeAs(const std::vector<uint8_t>& bytes, const dds_topic_descriptor_t& type) {
  return std::static_pointer_cast<const T>(deserialize(bytes.data(), bytes.size(), type));
}

}  // namespace artvs::dds
