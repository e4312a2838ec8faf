# Generated C and Python for every message in this folder; output only in the build tree.
file(GLOB DRL_LCM_FILES ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(GEN ${CMAKE_BINARY_DIR}/lcmtypes)
set(GEN_C "")
foreach(f ${DRL_LCM_FILES})
  get_filename_component(stem ${f} NAME_WE)
  list(APPEND GEN_C ${GEN}/c/drl_${stem}.c)
endforeach()
add_custom_command(
  OUTPUT ${GEN_C}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN}/c ${GEN}/python
  COMMAND ${LCM_GEN} -c --c-cpath ${GEN}/c --c-hpath ${GEN}/c -p --ppath ${GEN}/python ${DRL_LCM_FILES}
  DEPENDS ${DRL_LCM_FILES}
  COMMENT "lcm-gen: C and Python for lcmtypes/*.lcm")
add_library(drl_lcmtypes STATIC ${GEN_C})
# lcm-gen output is not ours to warn about.
target_compile_options(drl_lcmtypes PRIVATE -w)
target_include_directories(drl_lcmtypes PUBLIC ${GEN}/c ${LCM_INCLUDE})
target_link_libraries(drl_lcmtypes PUBLIC ${LCM_LIB})
