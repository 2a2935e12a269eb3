// ResolveFleetMember.
#include "common/fleet/fleet_member.hpp"

#include <stdexcept>

#include "common/config/resolve.hpp"

namespace srmt::fleet {

FleetMember ResolveFleetMember(const FleetMemberOptions& options, const config::Config& config,
                               const std::string& participant_name) {
  config::Validate(config);
  FleetMember m;
  m.experiment = options.experiment.empty() ? config.experiment.name : options.experiment;
  if (const std::string why = config::BadExperimentName(m.experiment); !why.empty()) {
    throw std::invalid_argument("--experiment: " + why);
  }
  m.model = config::ModelConfigFrom(config);
  m.participant.profiles_file = options.profiles_file;
  m.participant.domain_id = options.domain_id;
  m.participant.statistics = options.dds_statistics;
  m.participant.name = participant_name;
  return m;
}

}  // namespace srmt::fleet
