cmake_minimum_required(VERSION 3.25)
project(gltf-retime VERSION 0.3.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# The quick start builds the tool alone; tests and benchmarks are switched on by the test command.
option(RETIME_BUILD_TESTS "Build the GoogleTest suites, end-to-end tests and the sample generator" OFF)
option(RETIME_BUILD_BENCH "Build the Google Benchmark programs" OFF)
option(RETIME_BUILD_FUZZ "Build the libFuzzer harness (clang; pass -fsanitize=address,undefined in CMAKE_CXX_FLAGS)" OFF)
option(RETIME_BUILD_DOCS "Generate the man page from --help with help2man (when it is installed)" ON)

find_package(TinyGLTF REQUIRED)
find_package(draco REQUIRED)
find_package(meshoptimizer REQUIRED)  # EXT_/KHR_meshopt_compression decoding (Debian: libmeshoptimizer-dev)
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# SHA-256 for manifests, from libcrypto.a: the shared libcrypto.so.3 is 4.7 MB with some 21000
# relocations, which the loader processed at the start of every run (about 2 ms, a tenth of copying the
# 29 MB benchmark file) for one hash that only --manifest computes. The installed package still finds
# whichever libcrypto the consuming project's FindOpenSSL picks. Debian's libssl-dev ships libcrypto.a;
# -DRETIME_STATIC_CRYPTO=OFF links the shared one.
option(RETIME_STATIC_CRYPTO "Link libcrypto statically" ON)
if(RETIME_STATIC_CRYPTO)
  set(OPENSSL_USE_STATIC_LIBS TRUE)
  # a build directory configured before this found the shared library and cached it
  if(OPENSSL_CRYPTO_LIBRARY MATCHES "[.]so")
    unset(OPENSSL_CRYPTO_LIBRARY CACHE)
    unset(OPENSSL_SSL_LIBRARY CACHE)
  endif()
endif()
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
include(GNUInstallDirs)
# The Python module (python/, docs/python.md), built when pybind11 is found. It is built for Debian's
# /usr/bin/python3 when that exists (the one Blender embeds and python3-pybind11 serves), whatever python3
# comes first on PATH; -DPython3_EXECUTABLE=... chooses another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter for the module and the scripts")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
if(pybind11_FOUND AND Python3_Development.Module_FOUND)
  set(RETIME_PYTHON_DEFAULT ON)
else()
  set(RETIME_PYTHON_DEFAULT OFF)
endif()
option(RETIME_BUILD_PYTHON "Build the gltf_retime Python module (pybind11)" ${RETIME_PYTHON_DEFAULT})
if(RETIME_BUILD_PYTHON AND NOT RETIME_PYTHON_DEFAULT)
  message(FATAL_ERROR "RETIME_BUILD_PYTHON needs pybind11 and the Python headers for ${Python3_EXECUTABLE} "
                      "(Debian: pybind11-dev python3-pybind11 python3-dev, or scripts/install-deps.sh --tests); "
                      "-DRETIME_BUILD_PYTHON=OFF builds without the module")
endif()

add_subdirectory(lib)
add_subdirectory(cli)
if(RETIME_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(RETIME_BUILD_TESTS OR RETIME_BUILD_BENCH)
  add_subdirectory(samples)
endif()
if(RETIME_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RETIME_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(RETIME_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# --- install: the tool, its man page and bash completion, the library with a CMake package ----------
include(CMakePackageConfigHelpers)
install(TARGETS gltf-retime RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS retime EXPORT retimeTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY lib/include/retime DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT retimeTargets NAMESPACE retime:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/retime)
configure_package_config_file(cmake/retimeConfig.cmake.in ${CMAKE_BINARY_DIR}/retimeConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/retime)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/retimeConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/retimeConfig.cmake ${CMAKE_BINARY_DIR}/retimeConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/retime)
install(FILES cli/completion/gltf-retime.bash RENAME gltf-retime DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/gltf-retime)
# The documents (commands, safety, compaction, error figures, design, benchmarks) and their pictures; they link
# only to each other, so they read as installed.
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/gltf-retime FILES_MATCHING PATTERN "*.md" PATTERN "*.png")
# The preview player compiled into the tool carries three.js (MIT) and the Draco decoder (Apache-2.0).
install(FILES ${CMAKE_BINARY_DIR}/viewer/node_modules/three/LICENSE RENAME three.js-LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/gltf-retime)
install(FILES /usr/share/common-licenses/Apache-2.0 RENAME draco-LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/gltf-retime OPTIONAL)
# The Python package into the interpreter's site folder below the prefix (python/CMakeLists.txt).
if(RETIME_BUILD_PYTHON)
  install(TARGETS gltf_retime_core LIBRARY DESTINATION ${RETIME_PYTHON_INSTALL_DIR}/gltf_retime)
  install(FILES python/gltf_retime/__init__.py python/gltf_retime/__init__.pyi python/gltf_retime/__main__.py python/gltf_retime/py.typed
          ${CMAKE_BINARY_DIR}/python/install/_tool.py DESTINATION ${RETIME_PYTHON_INSTALL_DIR}/gltf_retime)
endif()
