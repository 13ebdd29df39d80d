# Joint surface tests (CGAL's self-intersection test runs inside arbormesh::joints'
# check_joint_surface, so the tests need no CGAL themselves). Included from tests/CMakeLists.txt.
# closest_point_test.cpp is a white-box test of a plain-C++ helper in joints/src.
find_package(TBB REQUIRED)
arbormesh_add_test_executable(arbormesh_joints_tests
  SANITIZE_UNIT_ONLY
  SOURCES
    joints/closest_point_test.cpp
    joints/joint_factory.cpp
    joints/skin_complex_test.cpp
    joints/skin_joint_test.cpp
  SLOW "SkinJoint.RandomJointsAreValid:SkinJoint.CrowdedJoint*:SkinComplex.SameMeshAsCgalOnRandomBalls"
  REALDATA "${arbormesh_realdata_tests}"
  LIBS arbormesh::joints arbormesh::skeleton TBB::tbb)
target_include_directories(arbormesh_joints_tests PRIVATE ${PROJECT_SOURCE_DIR}/joints/src)
