# Fleets over network namespaces as hosts (deploy/launch-fleet.sh with "ip netns exec"): needs
# root and iproute2; skipped (exit 77) otherwise. Label netns: `ctest -L netns`.
set(SRMT_NETNS_FLEET ${CMAKE_CURRENT_SOURCE_DIR}/netns_fleet.sh)
# A learner and two actor namespaces over UDP through the Discovery Server (~60 s).
add_test(NAME netns_fleet_two_actor_hosts
         COMMAND ${SRMT_NETNS_FLEET} ${CMAKE_BINARY_DIR} --actors 2 --seconds 40)
set_tests_properties(netns_fleet_two_actor_hosts PROPERTIES LABELS "integration;netns"
                     SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)
# 10% frame loss on the first actor's link (tc netem, or nftables where the kernel has no
# netem), with datagrams of one frame (--max-message-size 1472: with 64 KB datagrams, ~45
# fragments each, the lossy actor delivers nothing). In CI (~90 s).
add_test(NAME netns_fleet_packet_loss_10pct
         COMMAND ${SRMT_NETNS_FLEET} ${CMAKE_BINARY_DIR} --actors 2 --seconds 60 --loss 10
                 --max-message-size 1472)
set_tests_properties(netns_fleet_packet_loss_10pct PROPERTIES LABELS "integration;netns"
                     SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)
# Recovery (slow, not in CI): an actor's link down 30 s then up; the learner killed and
# resumed.
add_test(NAME netns_fleet_link_down_30s
         COMMAND ${SRMT_NETNS_FLEET} ${CMAKE_BINARY_DIR} --actors 2 --seconds 90
                 --link-down-at 20 --link-down-for 30)
# The learner killed with kill -9 at 25 s and restarted with --resume by the launcher.
add_test(NAME netns_fleet_learner_kill_resume
         COMMAND ${SRMT_NETNS_FLEET} ${CMAKE_BINARY_DIR} --actors 2 --seconds 50
                 --kill-learner-at 25)
set_tests_properties(netns_fleet_link_down_30s netns_fleet_learner_kill_resume PROPERTIES
                     LABELS "netns;slow" SKIP_RETURN_CODE 77 TIMEOUT 400 RUN_SERIAL TRUE)
# deploy/slurm-fleet.sbatch on a Slurm 22.05 cluster of namespace nodes (munged, slurmctld, a
# slurmd per node): it trains across the nodes, the monitor sees every worker, a node killed
# mid-run leaves the learner training, scancel stops everything and leaves no shared-memory
# file (~70 s).
add_test(NAME slurm_fleet_namespace_cluster
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_fleet.sh ${CMAKE_BINARY_DIR})
set_tests_properties(slurm_fleet_namespace_cluster PROPERTIES LABELS "integration;netns;slurm"
                     SKIP_RETURN_CODE 77 TIMEOUT 400 RUN_SERIAL TRUE)
# The data-parallel learner over MPI on two namespace hosts (mpirun with an `ip netns exec`
# launch agent, TCP between them): 2 ranks = 1 process bit for bit; a rank killed ends the job
# and its newest checkpoint resumes on 2 ranks to the uninterrupted run's weights; SIGTERM to
# mpirun ends the run as a budget would (~80 s).
add_test(NAME mpi_learner_two_namespace_hosts
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_learner.sh ${CMAKE_BINARY_DIR})
set_tests_properties(mpi_learner_two_namespace_hosts PROPERTIES LABELS "integration;netns;mpi"
                     SKIP_RETURN_CODE 77 TIMEOUT 400 RUN_SERIAL TRUE)
# Past one rack (label scale, not in the default run; ~15 min): 16 namespace hosts with 8
# actors each and a learner host (learner, Discovery Server, monitor), weights by unicast, by
# multicast and through a relay actor per host; every actor matched, no chunk lost, the
# monitor lists all 128, a weights version to every actor timed, the learner's bytes per
# version counted on its link, an actor host cut off and rejoining, a relay killed and its
# host's actors turning to the learner (docs/scale.md).
add_test(NAME netns_scale_128_actors_16_hosts
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns_scale.sh ${CMAKE_BINARY_DIR})
set_tests_properties(netns_scale_128_actors_16_hosts PROPERTIES
                     LABELS "netns;scale;slow" SKIP_RETURN_CODE 77 TIMEOUT 1500 RUN_SERIAL TRUE)
