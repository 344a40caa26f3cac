get_target_property(TINYGLTF_INCLUDE_DIRS TinyGLTF::TinyGLTF INTERFACE_INCLUDE_DIRECTORIES)

add_library(retime STATIC
  src/track.cpp
  src/rotation.cpp
  src/evaluate.cpp
  src/rate.cpp
  src/resample.cpp
  src/hemisphere.cpp
  src/deviation.cpp
)
target_include_directories(retime PUBLIC include)
target_link_libraries(retime PUBLIC glm::glm)
target_compile_options(retime PRIVATE -Wall -Wextra)
