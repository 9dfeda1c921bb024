# col_dds: protobuf messages on Fast DDS topics (type support, participant,
# typed writer/reader, the topic table) and the service toolkit every process
# uses (endpoints.h, control.h, stats_publisher.h). Fast DDS stays out of the
# public headers (participant.h, writer.h, reader.h, topics.h, wire.h).
add_library(col_dds STATIC
  control.cc
  dds_status.cc
  endpoint_qos.cc
  flags.cc
  participant.cc
  proto_type.cc
  shm_ports.cc
  reader.cc
  sole_writer.cc
  stats_publisher.cc
  topics.cc
  wire.cc
  writer.cc)
target_link_libraries(col_dds PUBLIC col_base col_proto PRIVATE fastrtps fastcdr CLI11::CLI11)
# Last-resort location of deploy/fastdds/local.xml (see ResolveProfileFile).
target_compile_definitions(col_dds PRIVATE COL_DDS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
col_warnings(col_dds)

# col_dds_clients: the seams over DDS, DdsReplayClient (col-replay's topics) and
# DdsVariableClient (col/weights), behind idl/core's interfaces.
add_library(col_dds_clients STATIC dds_replay_client.cc dds_variable_client.cc)
target_link_libraries(col_dds_clients PUBLIC col_dds col_core)
col_warnings(col_dds_clients)
