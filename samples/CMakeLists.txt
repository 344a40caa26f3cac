# The sample generator; `cmake --build build --target samples` rewrites samples/ from it.
add_executable(generate_samples generate.cpp)
target_link_libraries(generate_samples PRIVATE retime draco::draco)
# The library's internal base64 encoder writes the data: URI samples, rather than a copy of it here.
target_include_directories(generate_samples PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
add_custom_target(samples COMMAND generate_samples ${CMAKE_CURRENT_SOURCE_DIR} DEPENDS generate_samples
                  COMMENT "Regenerating the committed samples")
