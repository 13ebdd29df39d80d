# The arbormesh Python package: python/arbormesh/ (pure Python) over the native _arbormesh
# module (pybind11). Built into build/python/arbormesh so that PYTHONPATH=build/python works
# without installing; `cmake --install` puts it under lib/python3/dist-packages.
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_arbormesh module.cpp)
target_link_libraries(_arbormesh PRIVATE arbormesh::pipeline)
arbormesh_target_settings(_arbormesh)
set(arbormesh_python_dir ${CMAKE_BINARY_DIR}/python/arbormesh)
set_target_properties(_arbormesh PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${arbormesh_python_dir})
configure_file(arbormesh/__init__.py ${arbormesh_python_dir}/__init__.py COPYONLY)
set(ARBORMESH_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where cmake --install puts the arbormesh Python package (relative to the prefix)")
install(TARGETS _arbormesh LIBRARY DESTINATION ${ARBORMESH_PYTHON_INSTALL_DIR}/arbormesh)
install(FILES arbormesh/__init__.py DESTINATION ${ARBORMESH_PYTHON_INSTALL_DIR}/arbormesh)
