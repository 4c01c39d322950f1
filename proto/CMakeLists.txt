# The simcov.v1 contracts, compiled into one library.
set(SIMCOV_PROTOS
    simcov/v1/common.proto
    simcov/v1/world.proto
    simcov/v1/perception.proto
    simcov/v1/constellation.proto
    simcov/v1/broker.proto)
set(SIMCOV_PROTO_FILES)
foreach(p ${SIMCOV_PROTOS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${p})
    list(APPEND SIMCOV_PROTO_FILES ${p})
  endif()
endforeach()

add_library(simcov_proto ${SIMCOV_PROTO_FILES})
add_library(simcov::proto ALIAS simcov_proto)
set(SIMCOV_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${SIMCOV_PROTO_OUT})
target_include_directories(simcov_proto PUBLIC ${SIMCOV_PROTO_OUT})
target_link_libraries(simcov_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
protobuf_generate(TARGET simcov_proto LANGUAGE cpp
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${SIMCOV_PROTO_OUT})
protobuf_generate(TARGET simcov_proto LANGUAGE grpc
                  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
                  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${SIMCOV_PROTO_OUT})
# Generated code is not ours to keep warning-free.
target_compile_options(simcov_proto PRIVATE -Wno-unused-parameter)
