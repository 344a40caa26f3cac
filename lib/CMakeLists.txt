get_target_property(TINYGLTF_INCLUDE_DIRS TinyGLTF::TinyGLTF INTERFACE_INCLUDE_DIRECTORIES)

add_library(retime STATIC
  src/error.cpp
  src/track.cpp
  src/rotation.cpp
  src/evaluate.cpp
  src/rate.cpp
  src/resample.cpp
  src/hemisphere.cpp
  src/metric.cpp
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
  src/meshopt_encode.cpp
  src/pointer_targets.cpp
  src/encode.cpp
  src/refs.cpp
  src/glb.cpp
  src/gltf_write.cpp
  src/output_files.cpp
  src/resources.cpp
  src/json_text.cpp
  src/compact.cpp
  src/lookup.cpp
  src/preflight.cpp
  src/gates.cpp
  src/measure.cpp
  src/pipeline.cpp
  src/report.cpp
  src/batch.cpp
  src/inspect.cpp
  src/table.cpp
  src/plot.cpp
  src/report_page.cpp
  src/preview.cpp
  src/manifest.cpp
  src/memory.cpp
)
# The preview player (viewer/): three.js, GLTFLoader and the Draco decoder from npm, pinned by the lock file,
# bundled by esbuild into a generated source, so the tool carries its player and needs no file at run time.
find_program(NODE_EXECUTABLE node REQUIRED)
find_program(NPM_EXECUTABLE npm REQUIRED)
set(RETIME_VIEWER_DIR ${PROJECT_SOURCE_DIR}/viewer)
set(RETIME_VIEWER_BUILD ${CMAKE_BINARY_DIR}/viewer)
set(RETIME_PLAYER_SOURCE ${RETIME_VIEWER_BUILD}/player_bundle.cpp)
add_custom_command(
  OUTPUT ${RETIME_PLAYER_SOURCE}
  COMMAND ${NODE_EXECUTABLE} ${RETIME_VIEWER_DIR}/build.js ${RETIME_VIEWER_BUILD} ${RETIME_PLAYER_SOURCE}
  DEPENDS ${RETIME_VIEWER_DIR}/build.js ${RETIME_VIEWER_DIR}/src/player.js ${RETIME_VIEWER_DIR}/src/draco_geometry.mjs ${RETIME_VIEWER_DIR}/src/skinned_meshes.mjs ${RETIME_VIEWER_DIR}/package.json ${RETIME_VIEWER_DIR}/package-lock.json
  COMMENT "Bundling the preview player (npm ci from viewer/package-lock.json, then esbuild)"
  VERBATIM)
target_sources(retime PRIVATE ${RETIME_PLAYER_SOURCE})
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
