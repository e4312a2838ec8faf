# lcm-spy's decoding of the drl types, headless (only with -DDRL_JAVA=ON: make java); the test
# that runs it is tests/py/test_lcm_spy.py.
if(DRL_JAVA)
  set(SPY_DECODE_JAR ${CMAKE_BINARY_DIR}/lcmtypes/spy_decode.jar)
  add_custom_command(
    OUTPUT ${SPY_DECODE_JAR}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/classes
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${LCM_JAR} -d ${CMAKE_CURRENT_BINARY_DIR}/classes
            ${CMAKE_CURRENT_SOURCE_DIR}/SpyDecode.java
    COMMAND ${Java_JAR_EXECUTABLE} cf ${SPY_DECODE_JAR} -C ${CMAKE_CURRENT_BINARY_DIR}/classes .
    DEPENDS SpyDecode.java
    COMMENT "javac: SpyDecode (lcm-spy's type lookup, headless)")
  add_custom_target(spy_decode_jar ALL DEPENDS ${SPY_DECODE_JAR} drl_types_jar)
endif()
