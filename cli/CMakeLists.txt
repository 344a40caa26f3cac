add_executable(gltf-retime main.cpp errors.cpp run_files.cpp boundary_options.cpp convert.cpp resample.cpp inspect.cpp tracks.cpp plot.cpp preview.cpp)
target_link_libraries(gltf-retime PRIVATE retime CLI11::CLI11)
target_compile_definitions(gltf-retime PRIVATE RETIME_VERSION="${PROJECT_VERSION}")
target_compile_options(gltf-retime PRIVATE -Wall -Wextra)
# The C++ runtime linked in: loading and relocating libstdc++.so is about 1.7 ms of every run on the
# machines we measure (a run that fails at once takes 9 ms dynamic, 7.2 static), a tenth of copying
# a 29 MB file. libc stays shared, so LD_PRELOAD (the safety tests' fault shim) still reaches every
# system call. Sanitizer builds keep the shared runtime, which their interceptors expect.
option(RETIME_STATIC_CXX_RUNTIME "Link libstdc++ and libgcc into gltf-retime statically" ON)
if(RETIME_STATIC_CXX_RUNTIME AND NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  target_link_options(gltf-retime PRIVATE -static-libstdc++ -static-libgcc)
endif()

# The man page, generated from --help (and each subcommand's --help) by Debian's help2man.
find_program(HELP2MAN help2man)
if(RETIME_BUILD_DOCS AND HELP2MAN)
  set(MAN_PAGE ${CMAKE_BINARY_DIR}/man/gltf-retime.1)
  add_custom_command(
    OUTPUT ${MAN_PAGE}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/man
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/man-sections.sh $<TARGET_FILE:gltf-retime> ${CMAKE_BINARY_DIR}/man/sections.h2m
    COMMAND ${HELP2MAN} --no-info --name "retime glTF 2.0 animations with exact slerp"
            --include ${CMAKE_BINARY_DIR}/man/sections.h2m --output ${MAN_PAGE} $<TARGET_FILE:gltf-retime>
    DEPENDS gltf-retime ${CMAKE_CURRENT_SOURCE_DIR}/man-sections.sh
    COMMENT "Generating the man page with help2man")
  add_custom_target(man ALL DEPENDS ${MAN_PAGE})
  install(FILES ${MAN_PAGE} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
elseif(RETIME_BUILD_DOCS)
  message(STATUS "help2man not found: no man page (scripts/install-deps.sh installs it)")
endif()
