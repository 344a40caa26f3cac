# A project that uses the installed retime library the way its README says.
cmake_minimum_required(VERSION 3.25)
project(retime_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(retime CONFIG REQUIRED)
add_executable(consumer main.cpp nlohmann_first.cpp)
target_link_libraries(consumer PRIVATE retime::retime)
