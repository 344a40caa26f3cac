# The library never looks a member up with nlohmann's const operator[], whose missing-key case is an assert
# that release builds drop (reading past the map); it calls `required` (lib/src/read/json_check.hpp) instead, so no
# header of ours needs to redefine JSON_ASSERT. Checked by compiling every source of lib/ and cli/ against a
# copy of nlohmann/json.hpp, generated here, whose const key lookups are deprecated, with that warning an
# error; and by a probe that such a lookup does fail there (so the check can fail).
set(JSON_LOOKUPS_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/json_lookups/include)
set(_json_lookups_problem "")
get_target_property(_nlohmann_dirs nlohmann_json::nlohmann_json INTERFACE_INCLUDE_DIRECTORIES)
find_file(RETIME_NLOHMANN_JSON_HPP nlohmann/json.hpp PATHS ${_nlohmann_dirs} /usr/include NO_DEFAULT_PATH)
if(NOT RETIME_NLOHMANN_JSON_HPP)
  set(_json_lookups_problem "nlohmann/json.hpp not found")
else()
  file(READ ${RETIME_NLOHMANN_JSON_HPP} _json_hpp)
  foreach(_signature
      "const_reference operator[](const typename object_t::key_type& key) const"
      "const_reference operator[](T* key) const"
      "const_reference operator[](KeyType && key) const")
    string(FIND "${_json_hpp}" "${_signature}" _at)
    if(_at EQUAL -1)
      string(APPEND _json_lookups_problem "'${_signature}' not in ${RETIME_NLOHMANN_JSON_HPP}; ")
    else()
      string(REPLACE "${_signature}" "[[deprecated(\"const key lookup: use retime::required\")]] ${_signature}" _json_hpp "${_json_hpp}")
    endif()
  endforeach()
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/json_lookups/json.hpp.new "${_json_hpp}")
  # Copied only when it differs, so reconfiguring does not recompile the check.
  configure_file(${CMAKE_CURRENT_BINARY_DIR}/json_lookups/json.hpp.new ${JSON_LOOKUPS_INCLUDE}/nlohmann/json.hpp COPYONLY)
endif()

if(_json_lookups_problem)
  message(WARNING "json lookup check: ${_json_lookups_problem}")
  add_test(NAME json_lookups_probe COMMAND sh -c "echo 'the json lookup check cannot run: ${_json_lookups_problem}'; exit 1")
else()
  set(_json_lookup_sources "")
  foreach(_target retime gltf-retime)
    get_target_property(_sources ${_target} SOURCES)
    get_target_property(_dir ${_target} SOURCE_DIR)
    foreach(_source ${_sources})
      if(_source MATCHES "\\.cpp$" AND NOT _source MATCHES "player_bundle")
        cmake_path(ABSOLUTE_PATH _source BASE_DIRECTORY ${_dir} OUTPUT_VARIABLE _absolute)
        list(APPEND _json_lookup_sources ${_absolute})
      endif()
    endforeach()
  endforeach()
  # Part of the test build, so a new const lookup fails `cmake --build` at its line.
  add_library(json_lookup_check OBJECT ${_json_lookup_sources})
  target_include_directories(json_lookup_check BEFORE PRIVATE ${JSON_LOOKUPS_INCLUDE})
  target_include_directories(json_lookup_check PRIVATE $<TARGET_PROPERTY:retime,INCLUDE_DIRECTORIES>)
  target_compile_definitions(json_lookup_check PRIVATE $<TARGET_PROPERTY:retime,COMPILE_DEFINITIONS>
                             $<TARGET_PROPERTY:gltf-retime,COMPILE_DEFINITIONS>)
  target_link_libraries(json_lookup_check PRIVATE glm::glm nlohmann_json::nlohmann_json draco::draco_static
                        meshoptimizer::meshoptimizer OpenSSL::Crypto CLI11::CLI11)
  target_compile_options(json_lookup_check PRIVATE -O0 -g0 -Werror=deprecated-declarations)

  add_test(NAME json_lookups_probe
           COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only -Werror=deprecated-declarations
                   -I${JSON_LOOKUPS_INCLUDE} ${CMAKE_CURRENT_SOURCE_DIR}/json_lookups/probe.cpp)
  set_tests_properties(json_lookups_probe PROPERTIES PASS_REGULAR_EXPRESSION "const key lookup: use retime::required")
endif()
