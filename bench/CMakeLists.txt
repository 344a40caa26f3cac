find_package(benchmark REQUIRED)

add_executable(bench_engine bench_engine.cpp)
target_link_libraries(bench_engine PRIVATE retime benchmark::benchmark)
target_include_directories(bench_engine PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)  # the pose player is internal

add_executable(make_big_animation make_big_animation.cpp)
target_link_libraries(make_big_animation PRIVATE retime)

add_executable(make_rigs make_rigs.cpp)
target_link_libraries(make_rigs PRIVATE retime)

add_custom_target(bench
  COMMAND bench_engine --benchmark_min_time=0.5
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_file_bench.sh $<TARGET_FILE:gltf-retime> $<TARGET_FILE:make_big_animation> ${CMAKE_BINARY_DIR}/bench-files
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_reduce_bench.sh $<TARGET_FILE:gltf-retime> $<TARGET_FILE:make_rigs> $<TARGET_FILE:make_big_animation> ${CMAKE_BINARY_DIR}/bench-files
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_batch_bench.sh $<TARGET_FILE:gltf-retime> ${PROJECT_SOURCE_DIR}/samples ${CMAKE_BINARY_DIR}/bench-files
  DEPENDS bench_engine make_big_animation make_rigs gltf-retime
  USES_TERMINAL
  COMMENT "Engine micro-benchmarks, then whole-process file benchmarks")
