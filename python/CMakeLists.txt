# The extension module decrl._core: the C simulators, problems and learner of drl-train, for
# the Python package (pyproject.toml). Configured only with DRL_PYTHON_ONLY (scikit-build-core).
find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
Python_add_library(_core MODULE WITH_SOABI core/core.c core/env.c core/vec.c core/learn.c)
target_link_libraries(_core PRIVATE drl_train_core Python::NumPy)
target_compile_definitions(_core PRIVATE NPY_NO_DEPRECATED_API=NPY_1_22_API_VERSION)
# Python's and NumPy's headers do not build under the project's -Wmissing-prototypes and
# -Wshadow without noise; the module's own functions are static or declared in core/core.h.
target_compile_options(_core PRIVATE -Wno-missing-field-initializers)
install(TARGETS _core DESTINATION decrl)
# decrl._camera: the synthetic camera (C++ over OpenCV) for the ball-pushing environments'
# render_mode="camera_rgb_array", a module apart so that importing _core loads no OpenCV.
if(NOT TARGET drl_camera)
  add_subdirectory(${PROJECT_SOURCE_DIR}/sim/camera ${CMAKE_BINARY_DIR}/sim/camera)
endif()
Python_add_library(_camera MODULE WITH_SOABI core/camera.c)
target_link_libraries(_camera PRIVATE drl_camera Python::NumPy)
target_compile_definitions(_camera PRIVATE NPY_NO_DEPRECATED_API=NPY_1_22_API_VERSION)
install(TARGETS _camera DESTINATION decrl)
# The LCM message types lcm-gen makes (package drl, by the messages' own package name) and the
# channel names, so the package's log readers import them like any module.
install(DIRECTORY ${CMAKE_BINARY_DIR}/lcmtypes/python/drl DESTINATION .)
install(FILES ${CMAKE_BINARY_DIR}/lcmtypes/python/drl_constants.py DESTINATION decrl
        RENAME constants.py)
