#pragma once
// A ROS 2 node on plain Cyclone DDS (design/ROS2.md): ROS names to DDS topics, the QoS of ROS 2's profiles, XCDR1,
// ROS_DOMAIN_ID, and the `ros_discovery_info` sample that lists the node in `ros2 node list`. Readers hand each
// sample to a callback on Cyclone's receive thread; keep those callbacks short.
#include <dds/dds.h>

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace artvs::dds {

// ROS 2 QoS profiles (ros2/rmw qos_profiles.h) as this node uses them.
enum class Profile {
  SensorData,  // best effort, volatile, keep last `depth`: matches any image writer (realsense2_camera's reliable one)
  Default,     // reliable, volatile, keep last `depth` (10): what MoveIt Servo's twist reader asks for
  Latched,     // reliable, transient local, keep last `depth`: ROS 2's "latched" topics, ros_discovery_info (1)
};

// ROS names: `~/x` is private to the node, `x` is relative to the namespace, `/x` is absolute. Remaps apply to the
// resolved name's source form, as ROS 2's `-r from:=to` does.
std::string resolveName(const std::string& name, const std::string& ns, const std::string& node);

// SROS2 (ROS 2's DDS Security): with ROS_SECURITY_ENABLE=true, the participant authenticates with the enclave's
// certificate from ROS_SECURITY_KEYSTORE (`enclaves/<enclave>/`: identity_ca.cert.pem, cert.pem, key.pem,
// permissions_ca.cert.pem, governance.p7s, permissions.p7s, as `ros2 security create_enclave` writes them) and
// enforces the signed governance and permissions through Cyclone's security plugins. The enclave: `enclave`, or
// ROS_SECURITY_ENCLAVE_OVERRIDE, or "/". ROS_SECURITY_STRATEGY=Permissive runs unsecured when files are missing;
// Enforce (the default) refuses to start.
struct SecuritySettings {
  bool enabled = false;
  std::string enclave_dir;  // holds the six files
  std::string enclave = "/";
};
SecuritySettings securityFromEnvironment(const std::string& enclave = "");

class Participant {
 public:
  // domain: ROS_DOMAIN_ID when set (0 otherwise). The node is listed as `ns`/`name` once endpoints are created.
  // Security from the environment (securityFromEnvironment); Error when it is asked for and cannot be had.
  Participant(const std::string& node_name, const std::string& ns = "/", const std::string& enclave = "");
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  dds_entity_t handle() const { return participant_; }
  const std::string& nodeName() const { return name_; }
  const std::string& nodeNamespace() const { return ns_; }
  void remap(const std::string& from, const std::string& to) { remaps_[from] = to; }
  std::string resolve(const std::string& ros_name) const;  // fully qualified, after remaps
  // The DDS topic of a ROS topic (prefix "rt", or "rq"/"rr" for service requests/replies, suffixed by the caller).
  dds_entity_t topic(const std::string& dds_name, const dds_topic_descriptor_t& type);
  dds_qos_t* qos(Profile profile, int depth) const;         // caller frees with dds_delete_qos
  void addEndpoint(dds_entity_t endpoint, bool is_reader);  // updates ros_discovery_info

 private:
  void publishGraph();
  dds_entity_t participant_ = 0, graph_writer_ = 0;
  std::string name_, ns_;
  std::map<std::string, std::string> remaps_;
  std::map<std::string, dds_entity_t> topics_;
  std::vector<dds_guid_t> readers_, writers_;
  std::mutex mutex_;
};

// A typed writer: T is an idlc-generated struct, `type` its descriptor.
template <typename T>
class Writer {
 public:
  Writer(Participant& p, const std::string& dds_topic, const dds_topic_descriptor_t& type, Profile profile,
         int depth = 1) {
    dds_qos_t* q = p.qos(profile, depth);
    writer_ = dds_create_writer(p.handle(), p.topic(dds_topic, type), q, nullptr);
    dds_delete_qos(q);
    if (writer_ < 0) throw std::runtime_error("cannot create a DDS writer on " + dds_topic);
    p.addEndpoint(writer_, false);
  }
  bool write(const T& sample) const { return dds_write(writer_, &sample) == DDS_RETCODE_OK; }
  // Readers matched so far (a peer that listens).
  int matched() const {
    dds_publication_matched_status_t s;
    return dds_get_publication_matched_status(writer_, &s) == DDS_RETCODE_OK ? static_cast<int>(s.current_count) : 0;
  }
  dds_entity_t handle() const { return writer_; }

 private:
  dds_entity_t writer_ = 0;
};

// A typed reader: `on_sample` gets each sample, owned (freed when the last shared_ptr goes), with its info.
template <typename T>
class Reader {
 public:
  using Callback = std::function<void(std::shared_ptr<const T>, const dds_sample_info_t&)>;
  Reader(Participant& p, const std::string& dds_topic, const dds_topic_descriptor_t& type, Profile profile, int depth,
         Callback on_sample)
      : type_(&type), on_sample_(std::move(on_sample)) {
    dds_qos_t* q = p.qos(profile, depth);
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_data_available(l, &Reader::onData);
    reader_ = dds_create_reader(p.handle(), p.topic(dds_topic, type), q, l);
    dds_delete_listener(l);
    dds_delete_qos(q);
    if (reader_ < 0) throw std::runtime_error("cannot create a DDS reader on " + dds_topic);
    p.addEndpoint(reader_, true);
  }
  ~Reader() {
    dds_set_listener(reader_, nullptr);  // no callback into a destroyed object
    dds_delete(reader_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

 private:
  static void onData(dds_entity_t reader, void* arg) {
    auto* self = static_cast<Reader*>(arg);
    for (;;) {
      // Our own sample memory (not a loan), so that the callee may keep it beyond the callback.
      T* sample = static_cast<T*>(dds_alloc(sizeof(T)));
      void* samples[1] = {sample};
      dds_sample_info_t info;
      const dds_return_t n = dds_take(reader, samples, &info, 1, 1);
      if (n <= 0) {
        dds_sample_free(sample, self->type_, DDS_FREE_ALL);
        return;
      }
      const dds_topic_descriptor_t* type = self->type_;
      std::shared_ptr<const T> owned(sample,
                                     [type](const T* s) { dds_sample_free(const_cast<T*>(s), type, DDS_FREE_ALL); });
      if (info.valid_data) self->on_sample_(std::move(owned), info);
    }
  }
  const dds_topic_descriptor_t* type_;
  Callback on_sample_;
  dds_entity_t reader_ = 0;
};

}  // namespace artvs::dds
