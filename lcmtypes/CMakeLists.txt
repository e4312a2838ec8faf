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

# Java types for lcm-spy (make java, make spy): only with -DDRL_JAVA=ON, which then requires a
# JDK and LCM's lcm.jar (Debian: default-jdk-headless, liblcm-java; `make deps-java`).
option(DRL_JAVA "Build the Java message types (build/lcmtypes/drl_types.jar) for lcm-spy" OFF)
if(DRL_JAVA)
  find_package(Java 11 REQUIRED COMPONENTS Development)
  find_file(LCM_JAR lcm.jar HINTS ${LCM_PREFIX}/share/java /usr/share/java NO_DEFAULT_PATH)
  if(NOT LCM_JAR)
    message(FATAL_ERROR "DRL_JAVA=ON: lcm.jar not found (Debian package liblcm-java; make deps-java)")
  endif()
  set(GEN_JAVA "")
  foreach(f ${DRL_LCM_FILES})
    get_filename_component(stem ${f} NAME_WE)
    list(APPEND GEN_JAVA ${GEN}/java/drl/${stem}.java)
  endforeach()
  set(DRL_TYPES_JAR ${GEN}/drl_types.jar)
  add_custom_command(
    OUTPUT ${DRL_TYPES_JAR}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${GEN}/java ${GEN}/java-classes
    COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN}/java ${GEN}/java-classes
    COMMAND ${LCM_GEN} -j --jpath ${GEN}/java ${DRL_LCM_FILES}
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${LCM_JAR} -d ${GEN}/java-classes ${GEN_JAVA}
    COMMAND ${Java_JAR_EXECUTABLE} cf ${DRL_TYPES_JAR} -C ${GEN}/java-classes .
    DEPENDS ${DRL_LCM_FILES}
    COMMENT "lcm-gen -j and javac: ${DRL_TYPES_JAR}")
  add_custom_target(drl_types_jar ALL DEPENDS ${DRL_TYPES_JAR})
  set(DRL_TYPES_JAR ${DRL_TYPES_JAR} PARENT_SCOPE)
  set(LCM_JAR ${LCM_JAR} PARENT_SCOPE)
endif()
