# Solver checks of the .inp export with CalculiX (issue 6), and read-back of second-order and
# MSH 2.2 files with meshio and gmsh. Included by tests/CMakeLists.txt. The drivers use the
# system python (/usr/bin/python3 with numpy, meshio and gmsh from Debian); a test prints
# "SKIPPED: ..." and exits 77 (reported as skipped) when ccx or an input file is absent; every
# driver is judged by its exit code.
find_program(ARBORMESH_CCX ccx)
if(NOT ARBORMESH_CCX)
  message(STATUS "NOTICE: CalculiX (ccx) not found: the solver tests will report themselves skipped")
  set(ARBORMESH_CCX ccx)
endif()
set(arbormesh_solver_python /usr/bin/python3)
set(arbormesh_solver_dir ${CMAKE_CURRENT_BINARY_DIR}/scratch/solver)
set(arbormesh_trunk ${PROJECT_SOURCE_DIR}/examples/trees/straight_trunk.swc)

function(arbormesh_solver_test name case)
  add_test(NAME Solver.${name}
           COMMAND ${arbormesh_solver_python} ${CMAKE_CURRENT_SOURCE_DIR}/solver/solver_check.py
                   $<TARGET_FILE:arbormesh> ${ARBORMESH_CCX} ${arbormesh_solver_dir}/${name} ${case} ${ARGN})
  set_tests_properties(Solver.${name} PROPERTIES FAIL_REGULAR_EXPRESSION "FAIL" SKIP_RETURN_CODE 77 TIMEOUT 300
                       LABELS "solver;python")
endfunction()

# Straight 5 m x 0.15 m trunk, C3D10, clamped at BASE: Euler-Bernoulli and the cantilever formula.
arbormesh_solver_test(TrunkStatic trunk_static ${arbormesh_trunk})
arbormesh_solver_test(TrunkFrequency trunk_frequency ${arbormesh_trunk})
arbormesh_solver_test(TrunkOrthotropic trunk_orthotropic ${arbormesh_trunk})
# Material rule files: assignment by kind/order/radius/attribute, and clear errors (exit 1).
arbormesh_solver_test(MaterialRules rules ${arbormesh_trunk})

# Independent read-back (meshio, gmsh) of second-order .msh 4.1 / 2.2 / .vtu / .inp, and of MSH 2.2.
execute_process(COMMAND ${arbormesh_solver_python} -c "import meshio, gmsh, numpy" RESULT_VARIABLE arbormesh_no_meshio
                OUTPUT_QUIET ERROR_QUIET)
if(arbormesh_no_meshio EQUAL 0)
  add_test(NAME ReadBack.SecondOrder
           COMMAND ${arbormesh_solver_python} ${CMAKE_CURRENT_SOURCE_DIR}/solver/read_back_order2.py
                   $<TARGET_FILE:arbormesh> ${arbormesh_trunk} ${arbormesh_solver_dir}/read_back_order2)
  set_tests_properties(ReadBack.SecondOrder PROPERTIES TIMEOUT 300 LABELS python)
  add_test(NAME ReadBack.StraightTrunkMsh22
           COMMAND ${arbormesh_solver_python} ${CMAKE_CURRENT_SOURCE_DIR}/volume/read_back.py $<TARGET_FILE:arbormesh>
                   ${arbormesh_trunk} ${arbormesh_solver_dir}/read_back_msh22 --msh-version 2.2)
  set_tests_properties(ReadBack.StraightTrunkMsh22 PROPERTIES TIMEOUT 300 LABELS python)
endif()

# The wind-load example runs end to end on the bundled trunk.
add_test(NAME Example.WindLoad
         COMMAND ${arbormesh_solver_python} ${PROJECT_SOURCE_DIR}/examples/wind_load/wind_load.py
                 ${arbormesh_trunk} --arbormesh $<TARGET_FILE:arbormesh> --ccx ${ARBORMESH_CCX}
                 --workdir ${arbormesh_solver_dir}/wind_load)
set_tests_properties(Example.WindLoad PROPERTIES TIMEOUT 300 LABELS "solver;python")

# Trees with joints under self-weight and a lateral pressure on the windward bark: the job
# converges and the base reaction balances the loads to 0.5%.
arbormesh_solver_test(YTreeLoads tree_loads Y)
arbormesh_solver_test(RealTreeLoads tree_loads ${ARBORMESH_SHARED_DATA_DIR}/mtg/mappleT_F_0.mtg
                      --length-unit m --min-radius 0.005 --segments-per-circumference 16)

# The fibre field in CalculiX (issue 27): strongly orthotropic wood along each element's own
# fibre; a quarter-circle cantilever against Castigliano (and one fibre per piece far off), and
# a Y-tree's arms against beam theory.
foreach(case IN ITEMS curved_cantilever y_tree)
  add_test(NAME Solver.Fibre.${case}
           COMMAND ${arbormesh_solver_python} ${CMAKE_CURRENT_SOURCE_DIR}/solver/fibre_check.py
                   $<TARGET_FILE:arbormesh> ${ARBORMESH_CCX} ${arbormesh_solver_dir}/fibre_${case} ${case})
  set_tests_properties(Solver.Fibre.${case} PROPERTIES FAIL_REGULAR_EXPRESSION "FAIL" SKIP_RETURN_CODE 77
                       TIMEOUT 300 LABELS "solver;python")
endforeach()

# The export stage without a solver: second-order nodes, material rules, .inp text.
arbormesh_add_test_executable(arbormesh_solver_tests
  SOURCES solver/export_test.cpp
  LIBS arbormesh::volume arbormesh::branches)
