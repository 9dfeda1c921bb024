// Participant: the RAII owner of one Fast DDS DomainParticipant, created from a
// named profile of an explicitly loaded XML file (deploy/fastdds/local.xml by
// default). Writers and Readers are opened on a Participant and must be
// destroyed before it (checked). Creating Writers/Readers on one Participant from
// several threads is safe; the Participant itself has one owner.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "idl/base/status.h"

namespace col::dds {

class ParticipantImpl;

struct ParticipantConfig {
  // XML profiles file. Empty: $COL_DDS_PROFILE_FILE, else deploy/fastdds/local.xml
  // under $COL_SOURCE_DIR, in or above the executable's directory, or in the
  // source tree col was built from.
  std::string profile_file;
  // Participant profile to use: "local" (UDP on 127.0.0.1 + shared memory) or
  // "local-udp" (UDP on 127.0.0.1 only).
  std::string profile = "local";
  // DDS domain, 0..232. -1: $COL_DDS_DOMAIN if set, else 0. Processes only see
  // each other within one domain, so parallel test runs pick different ones.
  int domain_id = -1;
  // Participant name shown by DDS tools, e.g. "col-replay".
  std::string name = "col";
  // Data writer / reader profiles in the same file holding the timing knobs
  // (heartbeats, response delays). Topic semantics come from topics.h.
  std::string writer_profile = "col-writer";
  std::string reader_profile = "col-reader";
  // GUID prefixes (Participant::guid_prefix()) of the participants whose
  // col/control messages this process obeys: col-launch passes its own to each
  // child (--control-from). Empty: any sender, for a process started by hand.
  std::vector<std::string> control_from;
  // DDS Security (PKI-DH authentication, AES-GCM-GMAC encryption, signed
  // permissions; docs/security.md): this process's credentials folder, made by
  // deploy/security/make-credentials.sh, holding identity_ca.pem, cert.pem,
  // key.pem, permissions_ca.pem, governance.p7s and permissions.p7s. Empty: no
  // security (a secured participant then refuses to talk to this one).
  std::string security_dir;
};

// The credential files a security folder must hold, in the order listed above.
inline constexpr const char* kSecurityFiles[] = {"identity_ca.pem", "cert.pem",
                                                 "key.pem",         "permissions_ca.pem",
                                                 "governance.p7s",  "permissions.p7s"};

// The profile file `config` selects (see ParticipantConfig::profile_file), or
// NotFound listing the places searched.
Result<std::string> ResolveProfileFile(const ParticipantConfig& config);

// The domain `config` selects, or InvalidArgument for a bad value (config or env).
Result<int> ResolveDomainId(const ParticipantConfig& config);

class Participant {
 public:
  // Loads the profile file (once per process and file), checks that the named
  // profiles exist, and creates the participant.
  static Result<std::unique_ptr<Participant>> Create(const ParticipantConfig& config = {});

  // REQUIRES: every Writer and Reader opened on this participant is destroyed.
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  int domain_id() const;
  const std::string& profile_file() const;
  const ParticipantConfig& config() const;
  // This participant's GUID prefix as dotted hex ("01.0f.2a.…", 12 bytes): what
  // a reader's WriterId::participant shows for its writers.
  std::string guid_prefix() const;

  // For Writer and Reader (idl/dds/participant_impl.h).
  ParticipantImpl& impl() { return *impl_; }

 private:
  explicit Participant(std::unique_ptr<ParticipantImpl> impl);
  std::unique_ptr<ParticipantImpl> impl_;
};

}  // namespace col::dds
