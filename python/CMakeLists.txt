# gltf_retime, the Python module (docs/python.md): the package's .py files and the pybind11 extension
# gltf_retime._core over the library's in-memory entry, laid out in build/python/gltf_retime so that
# PYTHONPATH=build/python imports it from the build tree as the installed copy imports.
set(RETIME_PYTHON_BUILD_DIR ${CMAKE_BINARY_DIR}/python/gltf_retime)
pybind11_add_module(gltf_retime_core module.cpp)
set_target_properties(gltf_retime_core PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${RETIME_PYTHON_BUILD_DIR})
target_link_libraries(gltf_retime_core PRIVATE retime)
target_compile_definitions(gltf_retime_core PRIVATE RETIME_VERSION="${PROJECT_VERSION}")
target_compile_options(gltf_retime_core PRIVATE -Wall -Wextra)
add_dependencies(gltf_retime_core gltf-retime)  # `python3 -m gltf_retime` runs the tool beside it

set(RETIME_PYTHON_FILES __init__.py __init__.pyi __main__.py py.typed)  # installed by the top-level CMakeLists.txt
foreach(f ${RETIME_PYTHON_FILES})
  configure_file(gltf_retime/${f} ${RETIME_PYTHON_BUILD_DIR}/${f} COPYONLY)
endforeach()

# Where `cmake --install` puts the package, relative to the prefix: the interpreter's site-packages folder
# below its own prefix (Debian: lib/python3/dist-packages). Set RETIME_PYTHON_INSTALL_DIR for another.
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import sys; print(sys.prefix)" OUTPUT_VARIABLE RETIME_PYTHON_PREFIX
                OUTPUT_STRIP_TRAILING_WHITESPACE)
file(RELATIVE_PATH RETIME_PYTHON_SITE_DEFAULT ${RETIME_PYTHON_PREFIX} ${Python3_SITEARCH})
set(RETIME_PYTHON_INSTALL_DIR ${RETIME_PYTHON_SITE_DEFAULT} CACHE STRING "Folder below the install prefix that receives the gltf_retime package")

# _tool.py: where `python3 -m gltf_retime` finds the tool, relative to the package folder (__main__.py).
file(RELATIVE_PATH RETIME_TOOL_FROM_BUILD ${RETIME_PYTHON_BUILD_DIR} ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/gltf-retime)
file(CONFIGURE OUTPUT ${RETIME_PYTHON_BUILD_DIR}/_tool.py CONTENT "RELATIVE_TOOL = \"${RETIME_TOOL_FROM_BUILD}\"\n")
file(RELATIVE_PATH RETIME_TOOL_FROM_INSTALL ${CMAKE_INSTALL_PREFIX}/${RETIME_PYTHON_INSTALL_DIR}/gltf_retime
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}/gltf-retime)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/install/_tool.py CONTENT "RELATIVE_TOOL = \"${RETIME_TOOL_FROM_INSTALL}\"\n")
