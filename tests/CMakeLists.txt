find_package(GTest REQUIRED)
include(GoogleTest)

# The Khronos glTF-Validator, pinned by validator/package-lock.json and installed by a fixture test.
set(VALIDATOR_DIR ${CMAKE_CURRENT_SOURCE_DIR}/validator)
add_test(NAME validator_install COMMAND bash ${VALIDATOR_DIR}/install.sh)
set_tests_properties(validator_install PROPERTIES FIXTURES_SETUP validator)

add_executable(retime_tests
  test_rotation.cpp
  test_evaluate.cpp
  test_resample.cpp
  test_reduce.cpp
  test_compact.cpp
  test_job_key.cpp
  test_metric.cpp
  test_quantize.cpp
  test_table.cpp
  test_lookup.cpp
  test_base64.cpp
  test_json_members.cpp
)
target_link_libraries(retime_tests PRIVATE retime GTest::gtest_main)
# The lookup, base64 and Euler unwrapping tests are white-box: those are internal to the library.
target_include_directories(retime_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
gtest_discover_tests(retime_tests DISCOVERY_TIMEOUT 60)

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

add_executable(retime_file_tests support.cpp hostile.cpp test_io.cpp test_cli.cpp test_resample_files.cpp test_batch.cpp
  test_safety.cpp test_boundary.cpp test_hostile.cpp test_deviation.cpp test_cli_scripting.cpp test_reduce_files.cpp test_inspect_tracks.cpp
  test_table_import.cpp test_formats.cpp test_compress.cpp)
target_link_libraries(retime_file_tests PRIVATE retime draco::draco meshoptimizer::meshoptimizer GTest::gtest_main)
# White-box tests of the pose player and the shared-times cache, which are internal to the library, and
# hostile.cpp's data: URIs (written with the library's internal base64 encoder), and the model of a web
# player's rotations the report's pose figures play the output by.
target_sources(retime_file_tests PRIVATE test_played_rotations.cpp)
target_include_directories(retime_file_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
target_compile_definitions(retime_file_tests PRIVATE
  RETIME_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
  RETIME_TOOL_PATH="$<TARGET_FILE:gltf-retime>"
  RETIME_GENERATOR_PATH="$<TARGET_FILE:generate_samples>"
  RETIME_VALIDATOR_SCRIPT="${VALIDATOR_DIR}/validate.js"
  RETIME_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
  RETIME_FAULT_SHIM="$<TARGET_FILE:fault_shim>")
add_dependencies(retime_file_tests gltf-retime generate_samples fault_shim)

# Writes every hostile input into a folder (fuzzing seeds, manual checks).
add_executable(make_hostile make_hostile.cpp hostile.cpp support.cpp)
target_link_libraries(make_hostile PRIVATE retime draco::draco)
# hostile.cpp writes data: URIs with the library's internal base64 encoder.
target_include_directories(make_hostile PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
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
add_executable(retime_real_tests support.cpp test_real_files.cpp)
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
# generated rigs and the corpus at several option sets, each output played by three's GLTFLoader and
# AnimationMixer in Node.js (three from the preview player's pinned node_modules) and skinned as its shader
# does; the report's per-skin vertex maximum must not be below it. Cases known to fail today are listed in
# threejs/expected_failures.txt. The generated rigs come from the benchmark's generators.
if(RETIME_BUILD_BENCH)
  add_test(NAME threejs_playback COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/threejs/run.mjs $<TARGET_FILE:gltf-retime> ${PROJECT_SOURCE_DIR}/samples
           $<TARGET_FILE:make_rigs> $<TARGET_FILE:make_big_animation> ${CMAKE_BINARY_DIR}/viewer/node_modules ${VALIDATOR_DIR}/validate.js
           ${CMAKE_CURRENT_BINARY_DIR}/tmp/threejs ${CORPUS_DIR})
  set_tests_properties(threejs_playback PROPERTIES FIXTURES_REQUIRED corpus TIMEOUT 900)
endif()

# The installed package: a consumer project built against `cmake --install` into a temporary prefix.
add_test(NAME install_and_consume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/run.sh ${CMAKE_BINARY_DIR}
         ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/samples/arm.gltf)
set_tests_properties(install_and_consume PROPERTIES PASS_REGULAR_EXPRESSION "written 1, worst rotation deviation")
