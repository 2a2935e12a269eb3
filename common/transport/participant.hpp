// A DDS domain participant created from an XML profiles file (deploy/profiles/*.xml); the
// writers and readers of every topic are made from it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common/transport/topics.hpp"
#include "common/transport/transport_events.hpp"

namespace srmt::transport {

struct ParticipantConfig {
  // XML profiles file; empty: $SRMT_DDS_PROFILES, then $FASTRTPS_DEFAULT_PROFILES_FILE.
  std::string profiles_file;
  // Further profiles files loaded after it (e.g. test-only writer/reader profiles).
  std::vector<std::string> extra_profiles_files;
  std::string participant_profile = kParticipantProfile;
  int domain_id = 0;                  // one domain per experiment, 0..232
  std::string name = "srmt";          // shows in discovery tools
  TransportEvents::Handler on_event;  // optional, see TransportEvents
};

// The profiles file a config names, after the environment fallbacks; throws when none.
std::string ResolveProfilesFile(const std::string& profiles_file);

class ParticipantImpl;

// Owns the DDS participant, one publisher and one subscriber. Throws std::runtime_error when
// the profiles file does not load, names no such profile, or an entity cannot be created, and
// when another participant of this process used a different deployment profiles file (Fast
// DDS's profile registry is process-wide and every deployment file uses the same names).
// Writers and readers keep the participant alive until they are gone; destruction deletes
// every entity it still contains.
class Participant {
 public:
  explicit Participant(const ParticipantConfig& config);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  int domain_id() const;
  TransportEvents& events();
  const std::shared_ptr<ParticipantImpl>& impl() const { return impl_; }

 private:
  std::shared_ptr<ParticipantImpl> impl_;
};

}  // namespace srmt::transport
