# simcov broker: a relay of peer messages (never a decider).
add_library(simcov_broker_core core/channel.cc)
add_library(simcov::broker_core ALIAS simcov_broker_core)
target_link_libraries(simcov_broker_core PUBLIC simcov::geometry absl::status
                                                absl::strings)

add_library(simcov_broker_rpc rpc/broker_service.cc)
add_library(simcov::broker_rpc ALIAS simcov_broker_rpc)
target_link_libraries(simcov_broker_rpc PUBLIC simcov::broker_core
                                               simcov::proto simcov::rpc_client)

add_executable(simcov-broker main.cc)
target_link_libraries(simcov-broker PRIVATE simcov::broker_rpc
                                            simcov::rpc_common)

simcov_add_test(broker_channel_test SOURCES core/channel_test.cc
                LIBS simcov::broker_core)
simcov_add_test(broker_service_test SOURCES rpc/broker_service_test.cc
                LIBS simcov::broker_rpc simcov::rpc_client)
add_dependencies(broker_service_test simcov-broker)
