# The simcov.v1 contracts (and the standard health protocol that clients use
# to wait for readiness), compiled into one library.
set(SIMCOV_PROTOS
    simcov/v1/common.proto
    simcov/v1/world.proto
    simcov/v1/perception.proto
    simcov/v1/constellation.proto
    simcov/v1/broker.proto)
simcov_proto_library(simcov_proto ROOT ${CMAKE_CURRENT_SOURCE_DIR}
                     PROTOS grpc/health/v1/health.proto ${SIMCOV_PROTOS})
add_library(simcov::proto ALIAS simcov_proto)

# Test-only client of the reflection protocol. Must not be linked together
# with gRPC's reflection library (same message names).
simcov_proto_library(simcov_reflection_client_proto
                     ROOT ${CMAKE_CURRENT_SOURCE_DIR}
                     PROTOS testing/reflection_client.proto)
