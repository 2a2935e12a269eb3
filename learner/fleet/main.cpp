// srmt_learner: the learner process of the fleet: PPO on the trajectories srmt_actor processes
// send over DDS, weights published back after every update (learner_command.hpp).
#include "learner/fleet/learner_command.hpp"

int main(int argc, char** argv) { return srmt::learner::LearnerCommand(argc, argv); }
