get_target_property(TINYGLTF_INCLUDE_DIRS TinyGLTF::TinyGLTF INTERFACE_INCLUDE_DIRECTORIES)

add_library(retime STATIC
  # core
  src/core/error.cpp
  src/core/track.cpp
  src/core/rotation.cpp
  src/core/evaluate.cpp
  src/core/rate.cpp
  src/core/metric.cpp
  src/core/pointer_targets.cpp
  src/core/lookup.cpp
  src/core/memory.cpp
  src/core/json_parse.cpp
  src/core/format.cpp
  src/core/option_text.cpp
  src/core/document.cpp
  # boundary
  src/boundary/output_files.cpp
  src/boundary/resources.cpp
  src/boundary/boundary.cpp
  # read
  src/read/gltf_read.cpp
  src/read/decode.cpp
  src/read/json_check.cpp
  src/read/meshopt.cpp
  src/read/refs.cpp
  src/read/glb.cpp
  src/read/json_text.cpp
  src/read/draco.cpp
  # measure
  src/measure/deviation.cpp
  src/measure/pose.cpp
  src/measure/skin.cpp
  src/measure/pose_deviation.cpp
  src/measure/measure.cpp
  # transform
  src/transform/resample.cpp
  src/transform/hemisphere.cpp
  src/transform/reduce.cpp
  src/transform/quantize.cpp
  src/transform/meshopt_encode.cpp
  src/transform/compact.cpp
  src/transform/repair_document.cpp
  # write
  src/write/encode.cpp
  src/write/gltf_write.cpp
  # run
  src/run/preflight.cpp
  src/run/budget.cpp
  src/run/gates.cpp
  src/run/pipeline.cpp
  src/run/batch.cpp
  src/run/shard.cpp
  src/run/manifest.cpp
  # report
  src/report/report.cpp
  src/report/inspect.cpp
  src/report/table.cpp
  src/report/plot.cpp
  src/report/report_page.cpp
  src/report/preview.cpp
  src/report/panel.cpp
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
# The Python module (python/) links the library into a shared object.
set_target_properties(retime PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(retime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_include_directories(retime PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(retime SYSTEM PRIVATE ${TINYGLTF_INCLUDE_DIRS})
# tinygltf is compiled into gltf_read.cpp (see there); only Draco is linked.
target_link_libraries(retime PUBLIC glm::glm nlohmann_json::nlohmann_json PRIVATE draco::draco_static meshoptimizer::meshoptimizer Threads::Threads OpenSSL::Crypto)
# -Wrestrict: GCC 12 false positives inside std::string
target_compile_options(retime PRIVATE -Wall -Wextra $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(RETIME_BUILD_FUZZ)
  # Coverage feedback for libFuzzer: without it the harness mutates blind through the library.
  target_compile_options(retime PRIVATE -fsanitize=fuzzer-no-link)
endif()
