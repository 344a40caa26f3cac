find_package(GTest REQUIRED)
include(GoogleTest)
# The suites share tests/support (file builders, hostile inputs, CLI helpers); the white-box ones also
# reach the library's internal headers (lib/src/<stage>/), named with their stage folder.
include_directories(${CMAKE_CURRENT_SOURCE_DIR}/support ${PROJECT_SOURCE_DIR}/lib/src)

# The Khronos glTF-Validator, pinned by validator/package-lock.json and installed by a fixture test.
set(VALIDATOR_DIR ${CMAKE_CURRENT_SOURCE_DIR}/validator)
add_test(NAME validator_install COMMAND bash ${VALIDATOR_DIR}/install.sh)
set_tests_properties(validator_install PROPERTIES FIXTURES_SETUP validator)

add_executable(retime_tests
  unit/core/test_rotation.cpp
  unit/core/test_evaluate.cpp
  unit/transform/test_resample.cpp
  unit/transform/test_reduce.cpp
  unit/transform/test_compact.cpp
  unit/run/test_job_key.cpp
  unit/run/test_shard.cpp
  unit/core/test_metric.cpp
  unit/transform/test_quantize.cpp
  unit/report/test_table.cpp
  unit/core/test_lookup.cpp
  unit/report/test_escapes.cpp
  unit/boundary/test_base64.cpp
  unit/read/test_json_members.cpp
  unit/transform/test_meshopt_units.cpp
  unit/report/test_panel.cpp
  unit/core/test_option_text.cpp
)
target_link_libraries(retime_tests PRIVATE retime GTest::gtest_main)
gtest_discover_tests(retime_tests DISCOVERY_TIMEOUT 60)

# Includes point down the stage order (core -> boundary -> read -> measure -> transform -> write -> run ->
# report -> cli): no file includes a header of a later stage.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layers COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_layers.py ${PROJECT_SOURCE_DIR})
# README.md and docs/ against the tree (links, paths, design.md's file lists, the README's length) and against the
# built tool (each example block prints what it shows, every --help option is described, --help lists the exit codes).
add_test(NAME docs_links COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_docs.py ${PROJECT_SOURCE_DIR})
add_test(NAME docs_examples COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_docs.py
         --tool $<TARGET_FILE:gltf-retime> ${PROJECT_SOURCE_DIR})

# One formatting rule (.clang-format) over lib/, cli/ and tests/.
add_test(NAME format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_format.sh)

# A static check, so the sanitizer build (scripts/sanitize.sh) leaves it to the main one.
option(RETIME_CHECK_JSON_LOOKUPS "Compile lib/ and cli/ once more to check they make no const nlohmann key lookup" ON)
if(RETIME_CHECK_JSON_LOOKUPS)
  include(${CMAKE_CURRENT_SOURCE_DIR}/json_lookups/json_lookups.cmake)
endif()

# LD_PRELOAD fault injection for the safety tests (kills at renames, full disk, signals, truncation).
add_library(fault_shim MODULE fault/fault_shim.c)
set_target_properties(fault_shim PROPERTIES LANGUAGE C)
target_link_libraries(fault_shim PRIVATE dl)

# The real-exporter corpus (corpus/build.sh): Blender, three.js, gltfpack and glTF-Transform outputs,
# built once per test run by a fixture test, its tools pinned and its files' hashes checked.
set(CORPUS_DIR ${CMAKE_CURRENT_BINARY_DIR}/corpus)
add_test(NAME corpus_build COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/corpus/build.sh ${CORPUS_DIR})
set_tests_properties(corpus_build PROPERTIES FIXTURES_SETUP corpus FIXTURES_REQUIRED validator TIMEOUT 600)

# The converter corpus (converters/build.sh): Debian's assimp-testmodels exported by assimp-utils (.glb and .gltf)
# and opened by Blender's FBX, BVH and Collada importers, then saved as glTF; made at test time, never committed.
# converter_corpus runs each file through inspect, convert and resample, with and without --repair.
set(CONVERTERS_DIR ${CMAKE_CURRENT_BINARY_DIR}/converters)
add_test(NAME converter_corpus_build COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/converters/build.sh ${CONVERTERS_DIR})
set_tests_properties(converter_corpus_build PROPERTIES FIXTURES_SETUP converters TIMEOUT 300)
add_test(NAME converter_corpus COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/converters/run.py $<TARGET_FILE:gltf-retime>
         ${VALIDATOR_DIR}/validate.js ${CONVERTERS_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tmp/converters)
set_tests_properties(converter_corpus PROPERTIES FIXTURES_REQUIRED "converters;validator" TIMEOUT 600)

add_executable(retime_file_tests support/support.cpp support/hostile.cpp files/test_io.cpp files/test_cli.cpp files/test_resample_files.cpp files/test_batch.cpp
  files/test_safety.cpp files/test_boundary.cpp files/test_hostile.cpp unit/measure/test_deviation.cpp files/test_cli_scripting.cpp files/test_reduce_files.cpp files/test_inspect_tracks.cpp
  files/test_table_import.cpp files/test_formats.cpp unit/transform/test_compress.cpp files/test_output_paths.cpp files/test_memory_entry.cpp
  files/test_repair.cpp)
target_link_libraries(retime_file_tests PRIVATE retime draco::draco meshoptimizer::meshoptimizer GTest::gtest_main)
# White-box tests of the pose player and the shared-times cache, which are internal to the library, and
# support/hostile.cpp's data: URIs (written with the library's internal base64 encoder), and the model of a web
# player's rotations the report's pose figures play the output by.
target_sources(retime_file_tests PRIVATE unit/measure/test_played_rotations.cpp)
target_sources(retime_file_tests PRIVATE unit/measure/test_played_source.cpp)
# The report page's cap on panels and the preview's skin size, through the built tool.
target_sources(retime_file_tests PRIVATE unit/report/test_report_page.cpp)
# The budget of memory and work, end to end under address-space limits (prlimit, from util-linux).
target_sources(retime_file_tests PRIVATE files/test_budget.cpp)
# Meshes without a skin and morph targets in the pose figures: the sampled meshes (white-box) and the CLI.
target_sources(retime_file_tests PRIVATE unit/measure/test_rigid_meshes.cpp files/test_morph_rigid.cpp)
target_compile_definitions(retime_file_tests PRIVATE
  RETIME_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
  RETIME_TOOL_PATH="$<TARGET_FILE:gltf-retime>"
  RETIME_GENERATOR_PATH="$<TARGET_FILE:generate_samples>"
  RETIME_VALIDATOR_SCRIPT="${VALIDATOR_DIR}/validate.js"
  RETIME_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
  RETIME_FAULT_SHIM="$<TARGET_FILE:fault_shim>")
add_dependencies(retime_file_tests gltf-retime generate_samples fault_shim)

# Writes every hostile input into a folder (fuzzing seeds, manual checks).
add_executable(make_hostile support/make_hostile.cpp support/hostile.cpp support/support.cpp)
target_link_libraries(make_hostile PRIVATE retime draco::draco)
target_compile_definitions(make_hostile PRIVATE
  RETIME_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
  RETIME_TOOL_PATH="$<TARGET_FILE:gltf-retime>"
  RETIME_GENERATOR_PATH="$<TARGET_FILE:generate_samples>"
  RETIME_VALIDATOR_SCRIPT="${VALIDATOR_DIR}/validate.js"
  RETIME_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
  RETIME_FAULT_SHIM="$<TARGET_FILE:fault_shim>")
gtest_discover_tests(retime_file_tests DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_REQUIRED validator)

# Report pages and the preview player in headless Chromium (puppeteer-core pinned by browser/package-lock.json);
# skipped, saying why, when Chromium is not installed.
add_test(NAME browser_pages COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/run.sh $<TARGET_FILE:gltf-retime> ${PROJECT_SOURCE_DIR}/samples
         ${CMAKE_CURRENT_BINARY_DIR}/tmp/browser-pages)
set_tests_properties(browser_pages PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 PASS_REGULAR_EXPRESSION "[0-9]+ passed, 0 failed")
# The corpus tests: an executable of their own, so that only they wait for the corpus to be built.
add_executable(retime_real_tests support/support.cpp files/test_real_files.cpp)
target_link_libraries(retime_real_tests PRIVATE retime draco::draco GTest::gtest_main)
target_compile_definitions(retime_real_tests PRIVATE
  RETIME_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
  RETIME_TOOL_PATH="$<TARGET_FILE:gltf-retime>"
  RETIME_VALIDATOR_SCRIPT="${VALIDATOR_DIR}/validate.js"
  RETIME_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
  RETIME_FAULT_SHIM="$<TARGET_FILE:fault_shim>"
  RETIME_CORPUS_DIR="${CORPUS_DIR}")
add_dependencies(retime_real_tests gltf-retime fault_shim)
# corpus_build requires the validator fixture, so these get both.
gtest_discover_tests(retime_real_tests DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_REQUIRED corpus)

# What three.js plays against what the report says (threejs/run.mjs): the tool on the skinned samples,
# generated rigs, the corpus and the converter corpus at several option sets, each output played by three's
# GLTFLoader and AnimationMixer in Node.js (three from the preview player's pinned node_modules) and skinned as
# its shader does; the report's per-skin and per-mesh vertex maxima must not be below it, nor above 1.1 times
# it (+ 1e-6 of the diagonal). Cases known to fail today are listed in
# threejs/expected_failures.txt. The generated rigs come from the benchmark's generators.
if(RETIME_BUILD_BENCH)
  add_test(NAME threejs_playback COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/threejs/run.mjs $<TARGET_FILE:gltf-retime> ${PROJECT_SOURCE_DIR}/samples
           $<TARGET_FILE:make_rigs> $<TARGET_FILE:make_big_animation> ${CMAKE_BINARY_DIR}/viewer/node_modules ${VALIDATOR_DIR}/validate.js
           ${CMAKE_CURRENT_BINARY_DIR}/tmp/threejs ${CORPUS_DIR} ${CONVERTERS_DIR})
  set_tests_properties(threejs_playback PROPERTIES FIXTURES_REQUIRED "corpus;converters" TIMEOUT 900)
endif()

# The installed package: a consumer project built against `cmake --install` into a temporary prefix.
add_test(NAME install_and_consume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/run.sh ${CMAKE_BINARY_DIR}
         ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/samples/draco_arm.glb)
set_tests_properties(install_and_consume PROPERTIES PASS_REGULAR_EXPRESSION "written 1, worst rotation deviation")

# A real scheduler: a one-node Slurm cluster started by the script (as root) runs a job array of
# `resample --shard auto`, whose outputs must equal one run's; skipped, saying why, where it cannot start.
add_test(NAME slurm_shards COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/run.sh $<TARGET_FILE:gltf-retime> ${PROJECT_SOURCE_DIR}/samples
         ${CMAKE_CURRENT_BINARY_DIR}/tmp/slurm)
set_tests_properties(slurm_shards PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 400 RUN_SERIAL TRUE)

# The gltf_retime Python module (python/): pytest against the built tool, and in Blender's own Python.
if(RETIME_BUILD_PYTHON)
  add_test(NAME python_module COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests/test_module.py)
  set_tests_properties(python_module PROPERTIES TIMEOUT 300 ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;RETIME_TOOL=$<TARGET_FILE:gltf-retime>;RETIME_SAMPLES=${PROJECT_SOURCE_DIR}/samples")
  add_test(NAME python_blender COMMAND bash ${PROJECT_SOURCE_DIR}/python/tests/blender.sh ${CMAKE_BINARY_DIR}/python)
  set_tests_properties(python_blender PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()
