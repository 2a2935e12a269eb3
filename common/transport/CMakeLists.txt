# DDS transport: the only library that includes Fast DDS; everything else sees messages.hpp
# and the channel classes.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)

add_library(srmt_transport STATIC
  messages.cpp
  transport_events.cpp
  participant.cpp
  entity_listeners.cpp
  idl_conversions.cpp
  weights_channel.cpp
  trajectory_channel.cpp
  trajectory_blocks.cpp
  chunk_encoding.cpp
  status_channel.cpp
  metrics_channel.cpp
  decentralised_channel.cpp)
target_include_directories(srmt_transport PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_transport
  PUBLIC Threads::Threads
  PRIVATE srmt_idl srmt_checkpoint fastrtps fastcdr fmt::fmt spdlog::spdlog srmt_warnings)
# The profiles shipped in deploy/profiles, for tests, benchmarks and launchers.
set(SRMT_DDS_PROFILES_DIR "${PROJECT_SOURCE_DIR}/deploy/profiles" CACHE INTERNAL "")
