add_executable(gltf-retime main.cpp run_files.cpp convert.cpp resample.cpp)
target_link_libraries(gltf-retime PRIVATE retime CLI11::CLI11)
target_compile_definitions(gltf-retime PRIVATE RETIME_VERSION="${PROJECT_VERSION}")
target_compile_options(gltf-retime PRIVATE -Wall -Wextra)
