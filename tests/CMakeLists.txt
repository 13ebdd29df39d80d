if(NOT ARBORMESH_BUILD_TESTS)
  return()
endif()
find_package(GTest REQUIRED)
find_package(TBB REQUIRED)
include(GoogleTest)

# One test executable per module. Its tests are labelled `unit` (ctest -L unit: the edit-compile-
# test loop, under a minute), except those matched by REALDATA (gtest filter patterns: they read
# ../shared/data) and SLOW (long property tests), labelled `realdata` and `slow`. In the sanitizer
# build (scripts/test.sh) an executable marked SANITIZE_UNIT_ONLY registers its unit tests alone,
# less those matched by SANITIZE_EXCLUDE (each slow or real-data test costs minutes there).
function(arbormesh_add_test_executable name)
  cmake_parse_arguments(ARG "SANITIZE_UNIT_ONLY" "REALDATA;SLOW;SANITIZE_EXCLUDE" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common
                                             ${PROJECT_SOURCE_DIR}/skeleton/src)
  target_compile_definitions(${name} PRIVATE
    ARBORMESH_SHARED_DATA_DIR="${ARBORMESH_SHARED_DATA_DIR}"
    ARBORMESH_TEST_SCRATCH_DIR="${CMAKE_CURRENT_BINARY_DIR}/scratch"
    ARBORMESH_BINARY="$<TARGET_FILE:arbormesh>"
    ARBORMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  arbormesh_target_settings(${name})
  set(others "")
  set(unit_only OFF)
  if(ARBORMESH_SANITIZE AND ARG_SANITIZE_UNIT_ONLY)
    set(unit_only ON)
    if(ARG_SANITIZE_EXCLUDE)
      string(APPEND others ":${ARG_SANITIZE_EXCLUDE}")
    endif()
  endif()
  foreach(label IN ITEMS realdata slow)
    string(TOUPPER ${label} key)
    if(ARG_${key})
      if(NOT unit_only)
        gtest_discover_tests(${name} TEST_FILTER "${ARG_${key}}" DISCOVERY_TIMEOUT 60
                             PROPERTIES TIMEOUT 600 LABELS ${label})
      endif()
      string(APPEND others ":${ARG_${key}}")
    endif()
  endforeach()
  if(others)
    string(SUBSTRING "${others}" 1 -1 others)
    gtest_discover_tests(${name} TEST_FILTER "-${others}" DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS unit)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS unit)
  endif()
endfunction()

# Tests reading ../shared/data, by name.
set(arbormesh_realdata_tests "*Real*:*Walnut*:*walnut*:*Archi*:*Mapple*:*Agraf*:*RTwig*")

arbormesh_add_test_executable(arbormesh_core_tests
  SOURCES core/error_test.cpp core/largest_first_test.cpp core/port_disk_test.cpp core/units_test.cpp
  LIBS arbormesh::core)

arbormesh_add_test_executable(arbormesh_quadpatch_tests
  SOURCES quadpatch/quad_mesh_test.cpp
  LIBS arbormesh::quadpatch)

arbormesh_add_test_executable(arbormesh_skeleton_tests
  SOURCES
    skeleton/text_file_test.cpp
    skeleton/tree_builder_test.cpp
    skeleton/tree_model_test.cpp
    skeleton/regularize_test.cpp
    skeleton/collisions_test.cpp
    skeleton/union_volume_test.cpp
    skeleton/mtg_reader_test.cpp
    skeleton/mtg_writer_test.cpp
    skeleton/swc_test.cpp
    skeleton/treetools_test.cpp
    skeleton/qsm_test.cpp
    skeleton/real_files_test.cpp
    skeleton/lsystem_test.cpp
    skeleton/graph_test.cpp
  REALDATA "${arbormesh_realdata_tests}"
  LIBS arbormesh::skeleton arbormesh_lsystem TBB::tbb PkgConfig::MATIO)

# Thousands of corrupted versions of the real files must each give a clean error or a valid tree.
arbormesh_add_test_executable(arbormesh_mutation_tests
  SOURCES skeleton/mutation_test.cpp
  REALDATA "RealFiles/*"
  LIBS arbormesh::skeleton PkgConfig::MATIO)

arbormesh_add_test_executable(arbormesh_branches_tests
  SOURCES branches/branch_surface_test.cpp
  REALDATA "${arbormesh_realdata_tests}"
  LIBS arbormesh::branches arbormesh_lsystem)

include(ArbormeshImportedLibraries)  # TetGen::TetGen (imported targets are per folder)
arbormesh_add_test_executable(arbormesh_volume_tests
  SANITIZE_UNIT_ONLY SANITIZE_EXCLUDE "Tetrahedralize.TetGensAddedPointsAreBounded*"
  SOURCES volume/volume_test.cpp volume/fibre_field_test.cpp
  LIBS arbormesh::volume arbormesh::branches TBB::tbb TetGen::TetGen)  # TetGen's own .off reader
# White-box tests of the mesher runs (volume/src/mesher_process.h).
target_include_directories(arbormesh_volume_tests PRIVATE ${PROJECT_SOURCE_DIR}/volume/src)

# An independent check of written surfaces (CGAL's OFF reader and self-intersection test), run
# by the python read-back tests on the whole-tree surfaces.
find_package(CGAL REQUIRED)
add_executable(arbormesh_surface_check common/surface_check_tool.cpp)
target_link_libraries(arbormesh_surface_check PRIVATE CGAL::CGAL)
arbormesh_target_settings(arbormesh_surface_check)

# The solver tests (CalculiX) are listed beside their sources.
# The sanitizer build (scripts/test.sh) builds and runs only C++ unit tests; the tests that run
# the arbormesh executable through python are registered in the normal build only.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/solver/solver_tests.cmake AND NOT ARBORMESH_SANITIZE)
  include(${CMAKE_CURRENT_SOURCE_DIR}/solver/solver_tests.cmake)
endif()

# The joint tests (CGAL) are listed beside their sources.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/joints/joints_tests.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/joints/joints_tests.cmake)
endif()

arbormesh_add_test_executable(arbormesh_app_tests
  SOURCES app/cli_test.cpp
  LIBS arbormesh::skeleton arbormesh_lsystem nlohmann_json::nlohmann_json)
add_dependencies(arbormesh_app_tests arbormesh arbormesh-lsystem)

# cmake --install, then a project of its own built against the installed package.
if(NOT ARBORMESH_SANITIZE)
  add_test(NAME Install.ConsumerProject
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${CMAKE_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/scratch/install ${PROJECT_SOURCE_DIR}/examples/trees/straight_trunk.swc)
  set_tests_properties(Install.ConsumerProject PROPERTIES TIMEOUT 600 LABELS slow)
endif()

# Independent read-back of written meshes (meshio and gmsh's own reader), when python3-meshio
# and python3-gmsh are installed (scripts/setup.sh installs them).
set(ARBORMESH_PYTHON /usr/bin/python3)
execute_process(COMMAND ${ARBORMESH_PYTHON} -c "import meshio, gmsh, numpy" RESULT_VARIABLE arbormesh_no_meshio
                OUTPUT_QUIET ERROR_QUIET)
if(ARBORMESH_SANITIZE)
  # (see above: no python tests in the sanitizer build)
elseif(arbormesh_no_meshio EQUAL 0)
  add_test(NAME ReadBack.StraightTrunk
           COMMAND ${ARBORMESH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/volume/read_back.py $<TARGET_FILE:arbormesh>
                   ${PROJECT_SOURCE_DIR}/examples/trees/straight_trunk.swc ${CMAKE_CURRENT_BINARY_DIR}/scratch/read_back_trunk
                   --also-binary --no-fallbacks)
  add_test(NAME ReadBack.StraightTrunkGmsh
           COMMAND ${ARBORMESH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/volume/read_back.py $<TARGET_FILE:arbormesh>
                   ${PROJECT_SOURCE_DIR}/examples/trees/straight_trunk.swc
                   ${CMAKE_CURRENT_BINARY_DIR}/scratch/read_back_trunk_gmsh --mesher gmsh --no-fallbacks)
  # Whole trees with joints: closed genus-0 surfaces, volume near the skeleton's, conforming
  # tetrahedra (two small L-system trees; the joint stage is the slow one).
  add_test(NAME ReadBack.SyntheticTrees
           COMMAND ${ARBORMESH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/volume/synthetic_trees.py $<TARGET_FILE:arbormesh>
                   $<TARGET_FILE:arbormesh-lsystem> ${CMAKE_CURRENT_BINARY_DIR}/scratch/synthetic_trees 2 --volume
                   --surface-check $<TARGET_FILE:arbormesh_surface_check>)
  # Seed 17 (60 joints) has a joint whose skin nearly touches itself: remeshing it must stop
  # (a fan multiplying under splitting) and another route give the surface; it used to hang.
  add_test(NAME ReadBack.SyntheticTreesFoldedJoints
           COMMAND ${ARBORMESH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/volume/synthetic_trees.py $<TARGET_FILE:arbormesh>
                   $<TARGET_FILE:arbormesh-lsystem> ${CMAKE_CURRENT_BINARY_DIR}/scratch/synthetic_folded seeds:17
                   --surface-check $<TARGET_FILE:arbormesh_surface_check>)
  # The surface issue's hundred synthetic trees (seeds 0-99, 1 to 20 joints after merging):
  # closed, one piece, outward, tagged, no self-intersection (CGAL), volume within 10% of the
  # skeleton's union (crowded merged joints raise their shrink, joints/README.md).
  add_test(NAME ReadBack.HundredSyntheticTreeSurfaces
           COMMAND ${ARBORMESH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/volume/synthetic_trees.py $<TARGET_FILE:arbormesh>
                   $<TARGET_FILE:arbormesh-lsystem> ${CMAKE_CURRENT_BINARY_DIR}/scratch/synthetic_hundred 100
                   --max-joints 20 --surface-check $<TARGET_FILE:arbormesh_surface_check>)
  set_tests_properties(ReadBack.StraightTrunk ReadBack.StraightTrunkGmsh PROPERTIES TIMEOUT 600 LABELS python)
  set_tests_properties(ReadBack.SyntheticTrees ReadBack.SyntheticTreesFoldedJoints ReadBack.HundredSyntheticTreeSurfaces
                       PROPERTIES TIMEOUT 1200 LABELS "python;slow")
  # The longest test (~6 min): started first, so the rest of the suite runs beside it.
  set_tests_properties(ReadBack.HundredSyntheticTreeSurfaces PROPERTIES COST 10000)
  # Whole-tree surfaces of real files, read back by CGAL: closed, outward, no self-intersection
  # between pieces (walnut has sibling twigs crossing each other further out: pruned). One test
  # per file, so a missing file skips only its own.
  foreach(input IN ITEMS mtg/walnut.mtg mtg/agraf.mtg qsm/rTwig_QSM.csv)
    get_filename_component(stem ${input} NAME_WE)
    add_test(NAME ReadBack.WholeSurface.${stem}
             COMMAND ${ARBORMESH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/volume/whole_surface.py $<TARGET_FILE:arbormesh>
                     $<TARGET_FILE:arbormesh_surface_check> ${CMAKE_CURRENT_BINARY_DIR}/scratch/whole_surface_${stem}
                     "${ARBORMESH_SHARED_DATA_DIR}/${input}")
    set_tests_properties(ReadBack.WholeSurface.${stem} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900
                         LABELS "python;realdata;slow")
  endforeach()
  # A real tree end to end with default options: the TreeQSM cylinder model of aRchi's tree 1
  # (160 joints, ~1M tetrahedra).
  set(arbormesh_archi "${ARBORMESH_SHARED_DATA_DIR}/qsm/aRchi_Tree_1_TreeQSM.txt")
  if(EXISTS "${arbormesh_archi}")
    add_test(NAME ReadBack.ArchiQsm
             COMMAND ${ARBORMESH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/volume/read_back.py $<TARGET_FILE:arbormesh>
                     "${arbormesh_archi}" ${CMAKE_CURRENT_BINARY_DIR}/scratch/read_back_archi
                     # 6 before TetGen was run again with points inside the slivers it left
                     --max-slivers 0 --no-fallbacks)
    set_tests_properties(ReadBack.ArchiQsm PROPERTIES TIMEOUT 900 LABELS "python;realdata;slow")
  endif()
  # The wood fibre of every element follows the skeleton (issue 27), against the input's own
  # skeleton: the aRchi QSM, a 100-joint L-system tree and nine of the hundred synthetic trees
  # (~3 min on two busy cores).
  add_test(NAME Fibre.FollowsTheSkeleton
           COMMAND ${ARBORMESH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/volume/fibre_field.py $<TARGET_FILE:arbormesh>
                   $<TARGET_FILE:arbormesh-lsystem> ${CMAKE_CURRENT_BINARY_DIR}/scratch/fibre_field
                   --real "${arbormesh_archi}" --lsystem-joints 100:3 --seeds 3,14,25,36,47,58,69,80,91 --max-joints 20)
  set_tests_properties(Fibre.FollowsTheSkeleton PROPERTIES TIMEOUT 900 LABELS "python;realdata;slow")
  # The Python package (tests/python): read -> mesh -> write and to_meshio against the command
  # line, on the bundled trunk and on a small synthetic tree with joints (second order).
  if(TARGET _arbormesh)
    add_test(NAME Python.PackageTrunk
             COMMAND ${ARBORMESH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_package.py $<TARGET_FILE:arbormesh>
                     ${CMAKE_BINARY_DIR}/python ${PROJECT_SOURCE_DIR}/examples/trees/straight_trunk.swc
                     ${CMAKE_CURRENT_BINARY_DIR}/scratch/python_trunk)
    add_test(NAME Python.PackageSyntheticTreeOrder2
             COMMAND ${ARBORMESH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_package.py $<TARGET_FILE:arbormesh>
                     ${CMAKE_BINARY_DIR}/python ${CMAKE_CURRENT_SOURCE_DIR}/data/lsystem_5_joints_seed_4.mtg
                     ${CMAKE_CURRENT_BINARY_DIR}/scratch/python_lsystem order=2)
    set_tests_properties(Python.PackageTrunk Python.PackageSyntheticTreeOrder2 PROPERTIES TIMEOUT 600 LABELS python)
  endif()
else()
  message(WARNING "python3 with meshio, gmsh and numpy not found: the read-back tests are not registered")
endif()

# Every surface format through the readers users have (tests/volume/surface_formats.py): meshio,
# CGAL's (arbormesh_surface_check), Gmsh's (.ply, .stl) and TetGen's own (.off, .ply, .stl).
add_executable(arbormesh_tetgen_read common/tetgen_read_tool.cpp)
target_link_libraries(arbormesh_tetgen_read PRIVATE TetGen::TetGen)
arbormesh_target_settings(arbormesh_tetgen_read)
if(NOT ARBORMESH_SANITIZE AND arbormesh_no_meshio EQUAL 0)
  add_test(NAME ReadBack.SurfaceFormats
           COMMAND ${ARBORMESH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/volume/surface_formats.py $<TARGET_FILE:arbormesh>
                   $<TARGET_FILE:arbormesh_surface_check> $<TARGET_FILE:arbormesh_tetgen_read>
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/lsystem_5_joints_seed_4.mtg
                   ${CMAKE_CURRENT_BINARY_DIR}/scratch/surface_formats)
  set_tests_properties(ReadBack.SurfaceFormats PROPERTIES TIMEOUT 300 LABELS python)
endif()

# `arbormesh batch` and the Snakemake workflow (tests/batch/batch_test.py): three small L-system
# trees (a treetools forest of two, one MTG made to fail by its manifest line) and a file that
# cannot be read; resume, damaged outputs and interrupted runs; bad usage; the workflow's summary
# and its meshes against batch's, byte for byte (skipped without snakemake).
if(NOT ARBORMESH_SANITIZE)
  foreach(mode IN ITEMS run resume usage workflow)
    add_test(NAME Batch.${mode}
             COMMAND ${ARBORMESH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/batch/batch_test.py ${mode} $<TARGET_FILE:arbormesh>
                     $<TARGET_FILE:arbormesh-lsystem> ${CMAKE_CURRENT_BINARY_DIR}/scratch/batch_${mode}
                     --snakefile ${PROJECT_SOURCE_DIR}/workflows/Snakefile)
    set_tests_properties(Batch.${mode} PROPERTIES TIMEOUT 300 LABELS python SKIP_RETURN_CODE 77)
  endforeach()
endif()

# The pipeline as a library (tests/pipeline/pipeline_test.cpp): mesh_tree's result against its
# report and the report's JSON, the named steps, thread counts, write_outputs all or nothing.
# Each test meshes the 5-joint tree (some twice): `slow`, not in the edit-compile-test loop.
arbormesh_add_test_executable(arbormesh_pipeline_tests
  SLOW "Pipeline.*"
  SOURCES pipeline/pipeline_test.cpp
  LIBS arbormesh::pipeline nlohmann_json::nlohmann_json)

# The pictures and the HTML report (pipeline/render.h, report_html.h): the rasterizer on known
# shapes (tests/report/render_test.cpp); and a small L-system tree's report and preview from the
# command line, opened in headless Chromium (tests/report/report_test.py; skipped without it).
find_package(ZLIB REQUIRED)  # the test decodes the PNGs itself
arbormesh_add_test_executable(arbormesh_report_tests
  SOURCES report/render_test.cpp
  LIBS arbormesh::pipeline ZLIB::ZLIB)
if(NOT ARBORMESH_SANITIZE)
  add_test(NAME Report.HtmlInChromium
           COMMAND ${ARBORMESH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/report/report_test.py $<TARGET_FILE:arbormesh>
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/lsystem_5_joints_seed_4.mtg ${CMAKE_CURRENT_BINARY_DIR}/scratch/report)
  set_tests_properties(Report.HtmlInChromium PROPERTIES TIMEOUT 300 LABELS python SKIP_RETURN_CODE 77)
endif()

# arbormesh params, --config FILE, progress lines and the end-of-run summary (tests/app/config_test.cpp).
arbormesh_add_test_executable(arbormesh_config_tests
  SOURCES app/config_test.cpp
  LIBS arbormesh::core nlohmann_json::nlohmann_json)
add_dependencies(arbormesh_config_tests arbormesh)

# Issue 24, part 1: the point-cloud readers (tests/skeleton/cloud_readers_test.cpp): LAS 1.0-1.4
# in every point format, extra bytes, text and PLY clouds, bad files; RealClouds reads each file
# of ../shared/data/clouds (one test per file, label realdata).
arbormesh_add_test_executable(arbormesh_cloud_readers_tests
  SOURCES skeleton/cloud_readers_test.cpp
  REALDATA "*RealClouds*"
  LIBS arbormesh::skeleton)
# ... and the command line on clouds (tests/app/cloud_cli_test.cpp): check, skeleton, mesh of a
# synthetic two-tree scan; meshing it is slow.
arbormesh_add_test_executable(arbormesh_cloud_cli_tests
  SOURCES app/cloud_cli_test.cpp
  SLOW "CloudCli.Mesh*"
  LIBS arbormesh::skeleton arbormesh_synthetic_scan arbormesh_lsystem nlohmann_json::nlohmann_json)
add_dependencies(arbormesh_cloud_cli_tests arbormesh)

# Issue 24, part 2: point clouds to skeletons (tests/skeleton/cloud_skeleton_test.cpp): synthetic
# scans with their truth (examples/synthetic_scan.h), and the real cloud/QSM pairs of
# ../shared/data (CloudSkeletonRealPair.*, label realdata).
arbormesh_add_test_executable(arbormesh_cloud_skeleton_tests
  SOURCES skeleton/cloud_skeleton_test.cpp
  REALDATA "CloudSkeletonRealPair.*"
  LIBS arbormesh::skeleton arbormesh_lsystem arbormesh_synthetic_scan TBB::tbb)

# Quad tubes, caps, base and the whole tree's quads (issue 23, part 2).
arbormesh_add_test_executable(arbormesh_tree_quads_tests
  SOURCES quadpatch/tree_quads_test.cpp
  REALDATA "${arbormesh_realdata_tests}"
  LIBS arbormesh::quadpatch arbormesh::pipeline arbormesh::joints arbormesh_lsystem)
# ... and `arbormesh mesh --quads` read back by meshio and gmsh (.obj .ply .vtu .msh).
if(NOT ARBORMESH_SANITIZE AND arbormesh_no_meshio EQUAL 0)
  add_test(NAME ReadBack.QuadSurface
           COMMAND ${ARBORMESH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/quadpatch/quad_read_back.py $<TARGET_FILE:arbormesh>
                   ${PROJECT_SOURCE_DIR}/examples/trees/straight_trunk.swc
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/lsystem_5_joints_seed_4.mtg ${CMAKE_CURRENT_BINARY_DIR}/scratch/quad_read_back)
  set_tests_properties(ReadBack.QuadSurface PROPERTIES TIMEOUT 300 LABELS python)
endif()

# The joints' quad patches (issue 23, part 1): tests/quadpatch/joint_quads_test.cpp on hand-made
# and random joints (tests/joints/joint_factory.cpp); RandomJoints is slow, JointQuadsRealFiles.*
# reads ../shared/data.
arbormesh_add_test_executable(arbormesh_joint_quads_tests
  SOURCES quadpatch/joint_quads_test.cpp joints/joint_factory.cpp
  SLOW "JointQuads.RandomJoints"
  REALDATA "JointQuadsRealFiles.*"
  LIBS arbormesh::quadpatch arbormesh::joints arbormesh::skeleton)

# Issue 24: every cloud of ../shared/data/clouds meshes watertight or is refused cleanly, one
# ctest per file (tests/app/cloud_real_files_test.cpp; all realdata).
arbormesh_add_test_executable(arbormesh_cloud_real_files_tests
  SOURCES app/cloud_real_files_test.cpp
  REALDATA "${arbormesh_realdata_tests}"
  LIBS arbormesh::joints)
add_dependencies(arbormesh_cloud_real_files_tests arbormesh)
