# simcov_proto_library(TARGET ROOT dir PROTOS a.proto ...)
# Compiles .proto files (paths relative to ROOT) into a static library with
# messages and gRPC stubs. Generated headers keep the proto's path:
# ROOT/simcov/v1/x.proto -> #include "simcov/v1/x.pb.h".
function(simcov_proto_library target)
  cmake_parse_arguments(ARG "" "ROOT" "PROTOS;IMPORTS" ${ARGN})
  set(out ${CMAKE_CURRENT_BINARY_DIR}/gen)
  file(MAKE_DIRECTORY ${out})
  set(files)
  foreach(p ${ARG_PROTOS})
    list(APPEND files ${ARG_ROOT}/${p})
  endforeach()
  add_library(${target} ${files})
  target_include_directories(${target} PUBLIC ${out})
  target_link_libraries(${target} PUBLIC protobuf::libprotobuf gRPC::grpc++)
  protobuf_generate(TARGET ${target} LANGUAGE cpp
                    IMPORT_DIRS ${ARG_ROOT} ${ARG_IMPORTS}
                    PROTOC_OUT_DIR ${out})
  protobuf_generate(TARGET ${target} LANGUAGE grpc
                    GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
                    PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
                    IMPORT_DIRS ${ARG_ROOT} ${ARG_IMPORTS}
                    PROTOC_OUT_DIR ${out})
  # Generated code is not ours to keep warning-free.
  target_compile_options(${target} PRIVATE -Wno-unused-parameter)
endfunction()
