# The sample generator; `cmake --build build --target samples` rewrites samples/ from it.
add_executable(generate_samples generate.cpp)
target_link_libraries(generate_samples PRIVATE retime draco::draco)
add_custom_target(samples COMMAND generate_samples ${CMAKE_CURRENT_SOURCE_DIR} DEPENDS generate_samples
                  COMMENT "Regenerating the committed samples")
