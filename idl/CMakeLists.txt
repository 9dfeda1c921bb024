# col_base: the error type, logging and the main() runner every col library and
# binary uses. CLI11 (header-only) is private: main_runner.h and toml_config.h forward-declare
# CLI::App. toml++ is Debian's compiled library (its header is heavy: one .cc includes it).
add_library(col_base STATIC base/status.cc base/log.cc base/nonce.cc base/signals.cc base/subprocess.cc
                            base/main_runner.cc base/toml_config.cc base/stall_watch.cc)
target_link_libraries(col_base PUBLIC spdlog::spdlog Threads::Threads
                               PRIVATE CLI11::CLI11 tomlplusplus::tomlplusplus)
col_warnings(col_base)

# col_proto: the generated protobuf messages of every topic and file format.
# Imports are rooted at the repository ("idl/proto/spec.proto"), so the
# generated headers are included as "idl/proto/spec.pb.h".
set(COL_PROTOS spec transitions weights replay demos stats control checkpoint credit pilot)
set(COL_PROTO_SRCS)
foreach(name ${COL_PROTOS})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/proto/${name}.proto)
  set(out ${CMAKE_BINARY_DIR}/idl/proto/${name}.pb)
  add_custom_command(
    OUTPUT ${out}.cc ${out}.h
    COMMAND protobuf::protoc --cpp_out=${CMAKE_BINARY_DIR} -I ${CMAKE_SOURCE_DIR} ${src}
    DEPENDS ${src} protobuf::protoc
    COMMENT "protoc idl/proto/${name}.proto"
    VERBATIM)
  list(APPEND COL_PROTO_SRCS ${out}.cc)
endforeach()
add_library(col_proto STATIC ${COL_PROTO_SRCS})
target_include_directories(col_proto PUBLIC ${CMAKE_BINARY_DIR})
target_link_libraries(col_proto PUBLIC protobuf::libprotobuf)

# col_core: the vocabulary every role shares (idl/core/): EnvironmentSpec, Batch,
# the Policy interface, and the seams between the algorithm and the transport,
# ReplayClient and VariableClient.
add_library(col_core STATIC core/environment_spec.cc core/batch.cc core/variable_client.cc)
target_link_libraries(col_core PUBLIC col_base col_proto)
col_warnings(col_core)

# col_files: checksummed checkpoint envelopes shared by the replay and the learner,
# and the FNV-1a 64 that demonstration files (envsim) checksum their records with.
add_library(col_files STATIC checkpoint_file.cc)
target_link_libraries(col_files PUBLIC col_base col_proto)
col_warnings(col_files)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dds/CMakeLists.txt)
  add_subdirectory(dds)
endif()
