# The `geomatch` Python module (pybind11), built into build/python/ so that
# `PYTHONPATH=build/python python3 -c "import geomatch"` works from the build tree. No LibTorch.
# Debian's interpreter, whose python3-numpy and python3-pytest scripts/setup.sh installs (not a
# pyenv or venv interpreter that happens to come first on PATH).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development REQUIRED)
set(PYTHON_EXECUTABLE ${Python3_EXECUTABLE})  # what pybind11 looks for
set(GEOMATCH_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "the interpreter the module is for (tests/)")
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(geomatch_python MODULE geomatch_module.cpp py_arrays.cpp py_dataset.cpp py_predict.cpp py_interchange.cpp)
set_target_properties(geomatch_python PROPERTIES OUTPUT_NAME geomatch
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(geomatch_python PRIVATE geomatch_data geomatch_ik geomatch_sim geomatch_eval geomatch_scene ${CMAKE_DL_LIBS})
# `cmake --install build --component python` copies the module into the interpreter's
# site-packages (or GEOMATCH_PYTHON_DIR, e.g. a venv's).
set(GEOMATCH_PYTHON_DIR "${Python3_SITEARCH}" CACHE PATH "where `cmake --install` puts the geomatch module")
install(TARGETS geomatch_python LIBRARY DESTINATION "${GEOMATCH_PYTHON_DIR}" COMPONENT python)
