# Generate C++ types from the IDL at build time, into the build tree (never the repo).
set(GEI_IDL_FILES GeiTopics)
set(_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated/idl)
set(_gen_sources "")
foreach(_idl ${GEI_IDL_FILES})
  set(_out ${_gen_dir}/${_idl}.cxx ${_gen_dir}/${_idl}.h
           ${_gen_dir}/${_idl}PubSubTypes.cxx ${_gen_dir}/${_idl}PubSubTypes.h)
  add_custom_command(
    OUTPUT ${_out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen_dir}
    # -replace: without it a second run silently keeps stale files.
    # No -typeobject: nothing here needs TypeObjects (types match by name), and with them
    # every generated constructor (each sample, each BusVoltage of a GridState)
    # re-registers all 28 TypeObjects: 8-17 % of a house process's CPU.
    COMMAND ${FASTDDSGEN} -replace -d ${_gen_dir} ${CMAKE_CURRENT_SOURCE_DIR}/${_idl}.idl
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${_idl}.idl
    COMMENT "fastddsgen ${_idl}.idl"
    VERBATIM)
  list(APPEND _gen_sources ${_gen_dir}/${_idl}.cxx ${_gen_dir}/${_idl}PubSubTypes.cxx)
endforeach()
add_library(gei_idl STATIC ${_gen_sources})
# Included as "idl/GeiTopics.h".
target_include_directories(gei_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(gei_idl PUBLIC fastcdr fastrtps)
