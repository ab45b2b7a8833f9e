#include "dds.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "ros2_messages.h"

namespace artvs::dds {

std::string resolveName(const std::string& name, const std::string& ns, const std::string& node) {
  const std::string base = ns == "/" ? "" : ns;
  if (name.rfind("~/", 0) == 0) return base + "/" + node + name.substr(1);
  if (!name.empty() && name[0] == '/') return name;
  return base + "/" + name;
}

namespace {

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

// Where Debian installs Cyclone's security plugins (not on the loader's path); ARTVS_DDS_SECURITY_LIBS overrides.
std::string pluginPath(const char* name) {
  std::string dir = env("ARTVS_DDS_SECURITY_LIBS");
  if (dir.empty()) dir = ARTVS_DDS_SECURITY_DIR;
  return dir + "/" + name;
}

void addSecurity(dds_qos_t* q, const SecuritySettings& s) {
  const auto file = [&](const char* f) { return "file:" + s.enclave_dir + "/" + f; };
  const std::pair<const char*, std::string> props[] = {
      {"dds.sec.auth.library.path", pluginPath("libdds_security_auth.so")},
      {"dds.sec.auth.library.init", "init_authentication"},
      {"dds.sec.auth.library.finalize", "finalize_authentication"},
      {"dds.sec.auth.identity_ca", file("identity_ca.cert.pem")},
      {"dds.sec.auth.identity_certificate", file("cert.pem")},
      {"dds.sec.auth.private_key", file("key.pem")},
      {"dds.sec.access.library.path", pluginPath("libdds_security_ac.so")},
      {"dds.sec.access.library.init", "init_access_control"},
      {"dds.sec.access.library.finalize", "finalize_access_control"},
      {"dds.sec.access.permissions_ca", file("permissions_ca.cert.pem")},
      {"dds.sec.access.governance", file("governance.p7s")},
      {"dds.sec.access.permissions", file("permissions.p7s")},
      {"dds.sec.crypto.library.path", pluginPath("libdds_security_crypto.so")},
      {"dds.sec.crypto.library.init", "init_crypto"},
      {"dds.sec.crypto.library.finalize", "finalize_crypto"},
  };
  for (const auto& [name, value] : props) dds_qset_prop(q, name, value.c_str());
}

}  // namespace

SecuritySettings securityFromEnvironment(const std::string& enclave) {
  SecuritySettings s;
  if (env("ROS_SECURITY_ENABLE") != "true") return s;
  const std::string keystore = env("ROS_SECURITY_KEYSTORE");
  const std::string strategy = env("ROS_SECURITY_STRATEGY");
  const bool enforce = strategy != "Permissive";
  s.enclave = !env("ROS_SECURITY_ENCLAVE_OVERRIDE").empty() ? env("ROS_SECURITY_ENCLAVE_OVERRIDE")
              : !enclave.empty()                            ? enclave
                                                            : "/";
  s.enclave_dir = keystore + "/enclaves" + (s.enclave == "/" ? "" : s.enclave);
  std::string missing;
  for (const char* f :
       {"identity_ca.cert.pem", "cert.pem", "key.pem", "permissions_ca.cert.pem", "governance.p7s", "permissions.p7s"})
    if (std::FILE* fp = std::fopen((s.enclave_dir + "/" + f).c_str(), "rb")) std::fclose(fp);
    else missing += std::string(missing.empty() ? "" : ", ") + f;
  if (keystore.empty()) missing = "ROS_SECURITY_KEYSTORE is not set";
  if (!missing.empty()) {
    if (enforce)
      throw std::runtime_error("ROS_SECURITY_ENABLE=true, but the enclave " + s.enclave + " lacks: " + missing +
                               " (in " + s.enclave_dir + ")");
    std::fprintf(stderr, "SROS2 (Permissive): enclave %s lacks %s: running without security\n", s.enclave.c_str(),
                 missing.c_str());
    return SecuritySettings{};
  }
  s.enabled = true;
  return s;
}

Participant::Participant(const std::string& node_name, const std::string& ns, const std::string& enclave)
    : name_(node_name), ns_(ns) {
  uint32_t domain = 0;
  if (const char* d = std::getenv("ROS_DOMAIN_ID"); d && *d) {
    char* end = nullptr;
    const long v = std::strtol(d, &end, 10);
    if (*end != '\0' || v < 0 || v > 232)
      throw std::runtime_error("ROS_DOMAIN_ID must be 0..232, got " + std::string(d));
    domain = static_cast<uint32_t>(v);
  }
  const SecuritySettings security = securityFromEnvironment(enclave);
  dds_qos_t* q = dds_create_qos();
  // rmw_cyclonedds_cpp puts the security enclave in the participant's user data; ROS 2 tools read it.
  const std::string user_data = "enclave=" + security.enclave + ";";
  dds_qset_userdata(q, user_data.data(), user_data.size());
  if (security.enabled) addSecurity(q, security);
  participant_ = dds_create_participant(domain, q, nullptr);
  dds_delete_qos(q);
  if (participant_ < 0)
    throw std::runtime_error(std::string("cannot create a DDS participant: ") + dds_strretcode(participant_) +
                             " (check CYCLONEDDS_URI)");
  dds_qos_t* g = qos(Profile::Latched, 1);
  graph_writer_ = dds_create_writer(
      participant_, topic("ros_discovery_info", rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc), g, nullptr);
  dds_delete_qos(g);
}

Participant::~Participant() { dds_delete(participant_); }

std::string Participant::resolve(const std::string& ros_name) const {
  const std::string fq = resolveName(ros_name, ns_, name_);
  for (const auto& [from, to] : remaps_)
    if (from == ros_name || resolveName(from, ns_, name_) == fq) return resolveName(to, ns_, name_);
  return fq;
}

dds_entity_t Participant::topic(const std::string& dds_name, const dds_topic_descriptor_t& type) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (const auto it = topics_.find(dds_name); it != topics_.end()) return it->second;
  const dds_entity_t t = dds_create_topic(participant_, &type, dds_name.c_str(), nullptr, nullptr);
  if (t < 0) throw std::runtime_error("cannot create the DDS topic " + dds_name + ": " + dds_strretcode(t));
  topics_[dds_name] = t;
  return t;
}

dds_qos_t* Participant::qos(Profile profile, int depth) const {
  dds_qos_t* q = dds_create_qos();
  switch (profile) {
    case Profile::SensorData:
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
      break;
    case Profile::Default:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
      break;
    case Profile::Latched:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
      break;
  }
  // ROS 2 speaks XCDR1 (plain CDR); say so, whatever Cyclone would pick for a type.
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  return q;
}

void Participant::addEndpoint(dds_entity_t endpoint, bool is_reader) {
  dds_guid_t guid;
  if (dds_get_guid(endpoint, &guid) != DDS_RETCODE_OK) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    (is_reader ? readers_ : writers_).push_back(guid);
  }
  publishGraph();
}

void Participant::publishGraph() {
  std::lock_guard<std::mutex> lock(mutex_);
  using Info = rmw_dds_common_msg_dds__ParticipantEntitiesInfo_;
  using NodeInfo = rmw_dds_common_msg_dds__NodeEntitiesInfo_;
  using Gid = rmw_dds_common_msg_dds__Gid_;
  std::vector<Gid> readers(readers_.size()), writers(writers_.size());
  for (size_t i = 0; i < readers_.size(); ++i) std::memcpy(readers[i].data, readers_[i].v, 16);
  for (size_t i = 0; i < writers_.size(); ++i) std::memcpy(writers[i].data, writers_[i].v, 16);
  NodeInfo node{};
  std::strncpy(node.node_namespace, ns_.c_str(), sizeof(node.node_namespace) - 1);
  std::strncpy(node.node_name, name_.c_str(), sizeof(node.node_name) - 1);
  node.reader_gid_seq = {static_cast<uint32_t>(readers.size()), static_cast<uint32_t>(readers.size()), readers.data(),
                         false};
  node.writer_gid_seq = {static_cast<uint32_t>(writers.size()), static_cast<uint32_t>(writers.size()), writers.data(),
                         false};
  Info info{};
  dds_guid_t pg;
  if (dds_get_guid(participant_, &pg) == DDS_RETCODE_OK) std::memcpy(info.gid.data, pg.v, 16);
  info.node_entities_info_seq = {1, 1, &node, false};
  dds_write(graph_writer_, &info);
}

}  // namespace artvs::dds
