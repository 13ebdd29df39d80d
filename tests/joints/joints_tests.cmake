# Joint surface tests (CGAL's self-intersection test runs inside arbormesh::joints'
# check_joint_surface, so the tests need no CGAL themselves). Included from tests/CMakeLists.txt.
find_package(TBB REQUIRED)
arbormesh_add_test_executable(arbormesh_joints_tests
  SOURCES
    joints/joint_factory.cpp
    joints/skin_joint_test.cpp
  LIBS arbormesh::joints arbormesh::skeleton TBB::tbb)
