# A tree that breaks the layering the ways this project once did: a learner library in a cli/
# folder, named *_cli, linking and including the actor; common/rollout and common/transport
# including each other. check_layering.py must refuse it (layering_refuses_a_sideways_cli_library).
cmake_minimum_required(VERSION 3.16)
project(sideways LANGUAGES CXX)
add_subdirectory(actor)
add_subdirectory(learner/trainer/cli)
