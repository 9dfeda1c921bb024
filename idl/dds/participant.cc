#include "idl/dds/participant.h"

#include <google/protobuf/message.h>
#include <spdlog/spdlog.h>

#include <charconv>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <set>
#include <utility>
#include <vector>

#include "idl/base/mutex.h"
#include "idl/dds/dds_status.h"
#include "idl/dds/participant_impl.h"
#include "idl/dds/proto_type.h"

namespace col::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace fs = std::filesystem;

constexpr const char* kDefaultProfileRelPath = "deploy/fastdds/local.xml";
// UDP ports are 7400 + 250 * domain + offsets, which must stay below 65536.
constexpr int kMaxDomainId = 232;

std::string EnvOr(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return (v != nullptr && *v != '\0') ? std::string(v) : fallback;
}

// Loads each profile file once per process: Fast DDS keeps profiles globally.
Status LoadProfilesOnce(const std::string& path) {
  static Mutex mu;
  static std::set<std::string> loaded COL_GUARDED_BY(mu);
  MutexLock lock(&mu);
  if (loaded.count(path) != 0) return Status::Ok();
  auto rc = fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(path);
  COL_RETURN_IF_ERROR(
      FromReturnCode(rc, "loading DDS profiles file " + path + " (is it valid Fast DDS XML?)"));
  loaded.insert(path);
  return Status::Ok();
}

// Adds the built-in security plugins' properties for the credentials in `dir`
// (ParticipantConfig::security_dir), or NotFound naming a missing file.
Status AddSecurityProperties(const std::string& dir, fdds::DomainParticipantQos* qos) {
  std::error_code ec;
  const fs::path root = fs::absolute(dir, ec);
  for (const char* f : kSecurityFiles) {
    if (!fs::is_regular_file(root / f, ec)) {
      return NotFound("--security " + dir + ": " + (root / f).string() +
                      " is missing (make the folders with deploy/security/make-credentials.sh)");
    }
  }
  // Fast DDS reads "file://" followed by the path.
  auto file = [&](const char* f) { return "file://" + (root / f).string(); };
  auto& props = qos->properties().properties();
  const std::pair<std::string, std::string> entries[] = {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", file("identity_ca.pem")},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", file("cert.pem")},
      {"dds.sec.auth.builtin.PKI-DH.private_key", file("key.pem")},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", file("permissions_ca.pem")},
      {"dds.sec.access.builtin.Access-Permissions.governance", file("governance.p7s")},
      {"dds.sec.access.builtin.Access-Permissions.permissions", file("permissions.p7s")},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
  for (const auto& [name, value] : entries) props.emplace_back(name, value);
  return Status::Ok();
}

}  // namespace

Result<std::string> ResolveProfileFile(const ParticipantConfig& config) {
  std::error_code ec;
  if (!config.profile_file.empty()) {
    if (!fs::is_regular_file(config.profile_file, ec)) {
      return NotFound("DDS profile file " + config.profile_file + " (profile_file) does not exist");
    }
    return config.profile_file;
  }
  if (const char* env = std::getenv("COL_DDS_PROFILE_FILE"); env != nullptr && *env != '\0') {
    if (!fs::is_regular_file(env, ec)) {
      return NotFound(std::string("DDS profile file ") + env +
                      " (from COL_DDS_PROFILE_FILE) does not exist");
    }
    return std::string(env);
  }
  std::vector<fs::path> candidates;
  if (const char* src = std::getenv("COL_SOURCE_DIR"); src != nullptr && *src != '\0') {
    candidates.push_back(fs::path(src) / kDefaultProfileRelPath);
  }
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (fs::path dir = exe.parent_path(); !dir.empty(); dir = dir.parent_path()) {
      candidates.push_back(dir / kDefaultProfileRelPath);
      candidates.push_back(dir / "share/col/fastdds/local.xml");
      if (dir == dir.root_path()) break;
    }
  }
#ifdef COL_DDS_SOURCE_DIR
  candidates.push_back(fs::path(COL_DDS_SOURCE_DIR) / kDefaultProfileRelPath);
#endif
  std::string searched;
  for (const fs::path& p : candidates) {
    if (fs::is_regular_file(p, ec)) return p.string();
    if (!searched.empty()) searched += ", ";
    searched += p.string();
  }
  return NotFound("no DDS profile file: set profile_file or COL_DDS_PROFILE_FILE; searched " +
                  searched);
}

Result<int> ResolveDomainId(const ParticipantConfig& config) {
  int domain = config.domain_id;
  std::string source = "domain_id";
  if (domain < 0) {
    const std::string env = EnvOr("COL_DDS_DOMAIN", "");
    if (env.empty()) return 0;
    source = "COL_DDS_DOMAIN";
    auto [ptr, err] = std::from_chars(env.data(), env.data() + env.size(), domain);
    if (err != std::errc() || ptr != env.data() + env.size()) {
      return InvalidArgument("COL_DDS_DOMAIN='" + env + "' is not an integer");
    }
  }
  if (domain < 0 || domain > kMaxDomainId) {
    return InvalidArgument(source + " " + std::to_string(domain) + " is outside 0.." +
                           std::to_string(kMaxDomainId));
  }
  return domain;
}

Result<std::unique_ptr<Participant>> Participant::Create(const ParticipantConfig& config) {
  COL_ASSIGN_OR_RETURN(std::string file, ResolveProfileFile(config));
  COL_ASSIGN_OR_RETURN(int domain, ResolveDomainId(config));
  COL_RETURN_IF_ERROR(LoadProfilesOnce(file));

  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(config.profile, qos) !=
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    return NotFound("DDS participant profile '" + config.profile + "' is not in " + file);
  }
  qos.name(config.name);
  if (!config.security_dir.empty()) {
    COL_RETURN_IF_ERROR(AddSecurityProperties(config.security_dir, &qos));
  }
  fdds::DomainParticipant* p = factory->create_participant(domain, qos);
  if (p == nullptr) {
    return Unavailable("could not create DDS participant '" + config.name + "' in domain " +
                       std::to_string(domain) + " with profile '" + config.profile + "' of " +
                       file +
                       (config.security_dir.empty()
                            ? std::string()
                            : " and the credentials in " + config.security_dir +
                                  " (expired or not signed by its CA? permissions not granting "
                                  "domain " +
                                  std::to_string(domain) + "?)") +
                       " (see Fast DDS log above)");
  }
  spdlog::debug("DDS participant '{}' domain {} profile '{}' from {}", config.name, domain,
                config.profile, file);
  return std::unique_ptr<Participant>(
      new Participant(std::make_unique<ParticipantImpl>(config, file, domain, p)));
}

Participant::Participant(std::unique_ptr<ParticipantImpl> impl) : impl_(std::move(impl)) {}
Participant::~Participant() = default;

int Participant::domain_id() const { return impl_->domain_id; }
const std::string& Participant::profile_file() const { return impl_->profile_file; }
const ParticipantConfig& Participant::config() const { return impl_->config; }
std::string Participant::guid_prefix() const {
  const auto& prefix = impl_->native()->guid().guidPrefix;
  return GuidPrefixString(prefix.value, sizeof(prefix.value));
}

std::string GuidPrefixString(const unsigned char* bytes, size_t n) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) out += '.';
    out += kHex[bytes[i] >> 4];
    out += kHex[bytes[i] & 0xf];
  }
  return out;
}

ParticipantImpl::ParticipantImpl(ParticipantConfig config_in, std::string profile_file_in,
                                 int domain_id_in, fdds::DomainParticipant* participant)
    : config(std::move(config_in)),
      profile_file(std::move(profile_file_in)),
      domain_id(domain_id_in),
      participant_(participant) {}

ParticipantImpl::~ParticipantImpl() {
  COL_CHECK_MSG(endpoints.load() == 0,
                "destroy every Writer and Reader before the Participant they were opened on");
  COL_CHECK(topics_.empty());
  // Fixed order: (endpoints and topics are gone) contained entities, then the participant.
  participant_->delete_contained_entities();
  auto rc = fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  if (rc != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    spdlog::warn("{}", FromReturnCode(rc, "deleting DDS participant").ToString());
  }
}

Result<fdds::Topic*> ParticipantImpl::AcquireTopic(const TopicSpec& spec,
                                                   const google::protobuf::Message& prototype) {
  const std::string name(spec.name);
  MutexLock lock(&mu_);
  auto it = topics_.find(name);
  if (it != topics_.end()) {
    ++it->second.refs;
    return it->second.topic;
  }
  const std::string type_name = ProtoType::DdsTypeName(prototype);
  if (participant_->find_type(type_name).empty()) {
    fdds::TypeSupport type(new ProtoType(prototype, spec.qos.initial_payload_bytes));
    COL_RETURN_IF_ERROR(
        FromReturnCode(type.register_type(participant_), "registering DDS type " + type_name));
  }
  fdds::Topic* topic = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) {
    return Internal("could not create DDS topic " + name + " of type " + type_name);
  }
  topics_[name] = TopicEntry{topic, 1};
  return topic;
}

void ParticipantImpl::ReleaseTopic(fdds::Topic* topic) {
  MutexLock lock(&mu_);
  auto it = topics_.find(topic->get_name());
  COL_CHECK(it != topics_.end() && it->second.topic == topic);
  if (--it->second.refs > 0) return;
  auto rc = participant_->delete_topic(topic);
  if (rc != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    spdlog::warn("{}", FromReturnCode(rc, "deleting DDS topic " + it->first).ToString());
  }
  topics_.erase(it);
}

}  // namespace col::dds
