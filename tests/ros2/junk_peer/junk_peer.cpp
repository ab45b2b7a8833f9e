// artvs_dds_junk_peer TOPIC_KIND HEX...: publishes each HEX payload on rt/color/image_raw (TOPIC_KIND image) or
// rt/color/camera_info (info) under the ROS 2 type name, as the bytes after the CDR header and the junk sequence's
// 4-byte count: so the receiver reads an Image or CameraInfo whose fields are exactly these bytes. Exits 0 once
// each payload went to a matched reader, 3 when no reader matched.
#include <dds/dds.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "junk.h"

int main(int argc, char** argv) {
  if (argc < 3) return 2;
  const bool image = std::strcmp(argv[1], "image") == 0;
  const char* d = std::getenv("ROS_DOMAIN_ID");
  const dds_entity_t p = dds_create_participant(d ? static_cast<dds_domainid_t>(std::atoi(d)) : 0, nullptr, nullptr);
  if (p < 0) return 1;
  const dds_entity_t t =
      dds_create_topic(p, image ? &sensor_msgs_msg_dds__Image__desc : &sensor_msgs_msg_dds__CameraInfo__desc,
                       image ? "rt/color/image_raw" : "rt/color/camera_info", nullptr, nullptr);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  const dds_entity_t w = dds_create_writer(p, t, q, nullptr);
  dds_delete_qos(q);
  bool matched = false;
  for (int i = 0; i < 200 && !matched; ++i) {  // up to 20 s for the node's reader
    dds_publication_matched_status_t s;
    matched = dds_get_publication_matched_status(w, &s) == DDS_RETCODE_OK && s.current_count > 0;
    if (!matched) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (!matched) return 3;  // the node's reader never matched: the bytes would prove nothing
  for (int i = 2; i < argc; ++i) {
    std::vector<uint8_t> bytes;
    for (const char* h = argv[i]; h[0] && h[1]; h += 2)
      bytes.push_back(static_cast<uint8_t>(std::stoi(std::string(h, 2), nullptr, 16)));
    sensor_msgs_msg_dds__Image_ sample{
        {static_cast<uint32_t>(bytes.size()), static_cast<uint32_t>(bytes.size()), bytes.data(), false}};
    dds_write(w, &sample);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  dds_delete(p);
  return 0;
}
