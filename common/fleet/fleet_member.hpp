// What every process of a fleet (srmt_learner, srmt_actor) is told and resolves alike before it
// joins: the experiment it serves, the DDS domain and profiles, the statistics it publishes;
// from them and the config, the experiment's name (checked), the model and the participant.
#pragma once

#include <string>

#include "common/config/config.hpp"
#include "common/model/config.hpp"
#include "common/transport/participant.hpp"

namespace srmt::fleet {

struct FleetMemberOptions {
  std::string experiment;     // empty: the config's experiment.name
  int domain_id = 0;          // one per experiment, 0..232
  std::string profiles_file;  // empty: $SRMT_DDS_PROFILES
  // Fast DDS statistics topics to publish ("" none, "all", or a ';'-separated list; see
  // transport::ParticipantConfig::statistics).
  std::string dds_statistics;
};

struct FleetMember {
  std::string experiment;
  model::ModelConfig model;
  transport::ParticipantConfig participant;  // named `participant_name`
};

// Validates `config` (config::Validate), then resolves the experiment (refusing a name
// config::BadExperimentName refuses, as "--experiment: ..."), the model and the participant.
// Throws std::invalid_argument / config::ConfigError.
FleetMember ResolveFleetMember(const FleetMemberOptions& options, const config::Config& config,
                               const std::string& participant_name);

}  // namespace srmt::fleet
