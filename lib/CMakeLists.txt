get_target_property(TINYGLTF_INCLUDE_DIRS TinyGLTF::TinyGLTF INTERFACE_INCLUDE_DIRECTORIES)

add_library(retime STATIC
  src/track.cpp
  src/rotation.cpp
  src/evaluate.cpp
  src/rate.cpp
  src/resample.cpp
  src/hemisphere.cpp
  src/reduce.cpp
  src/quantize.cpp
  src/deviation.cpp
  src/pose.cpp
  src/skin.cpp
  src/pose_deviation.cpp
  src/gltf_read.cpp
  src/decode.cpp
  src/json_check.cpp
  src/meshopt.cpp
  src/pointer_targets.cpp
  src/encode.cpp
  src/refs.cpp
  src/glb.cpp
  src/gltf_write.cpp
  src/output_files.cpp
  src/resources.cpp
  src/json_text.cpp
  src/pipeline.cpp
  src/report.cpp
  src/batch.cpp
  src/inspect.cpp
  src/table.cpp
  src/plot.cpp
  src/manifest.cpp
  src/memory.cpp
)
target_include_directories(retime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_include_directories(retime SYSTEM PRIVATE ${TINYGLTF_INCLUDE_DIRS})
# tinygltf is compiled into gltf_read.cpp (see there); only Draco is linked.
target_link_libraries(retime PUBLIC glm::glm nlohmann_json::nlohmann_json PRIVATE draco::draco_static meshoptimizer::meshoptimizer Threads::Threads OpenSSL::Crypto)
# -Wrestrict: GCC 12 false positives inside std::string
target_compile_options(retime PRIVATE -Wall -Wextra $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(RETIME_BUILD_FUZZ)
  # Coverage feedback for libFuzzer: without it the harness mutates blind through the library.
  target_compile_options(retime PRIVATE -fsanitize=fuzzer-no-link)
endif()
