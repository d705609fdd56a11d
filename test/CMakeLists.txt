# Cross-component tests: the toolchain chain and the case verifications.
mpsflow_add_test(NAME toolchain_poisson_cg_jacobi SOURCES test_toolchain_poisson.cpp
                 LIBS mpsflow_pressure mpsflow_io LABELS "unit;toolchain"
                 ARGS ${CMAKE_SOURCE_DIR}/input/solvers/cg-jacobi.xml)
# The same executable, another solver file: solver settings change without recompiling.
add_test(NAME toolchain_poisson_cg_chebyshev COMMAND toolchain_poisson_cg_jacobi
         ${CMAKE_SOURCE_DIR}/input/solvers/cg-chebyshev.xml WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
add_test(NAME toolchain_poisson_gmres_ilut COMMAND toolchain_poisson_cg_jacobi
         ${CMAKE_SOURCE_DIR}/input/solvers/gmres-ilut.xml WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
add_test(NAME toolchain_poisson_cg_riluk_kk COMMAND toolchain_poisson_cg_jacobi
         ${CMAKE_SOURCE_DIR}/input/solvers/cg-riluk-kk.xml WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
add_test(NAME toolchain_poisson_cg_muelu COMMAND toolchain_poisson_cg_jacobi
         ${CMAKE_SOURCE_DIR}/input/solvers/cg-muelu.xml WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(toolchain_poisson_cg_chebyshev toolchain_poisson_gmres_ilut toolchain_poisson_cg_riluk_kk
                     toolchain_poisson_cg_muelu PROPERTIES
                     LABELS "unit;toolchain" ENVIRONMENT "${MPSFLOW_TEST_ENV}" TIMEOUT 300)

# ---------------------------------------------------------------- case runs and their checks
# mpsflow_case_test(NAME name CHECK "script args" ARGS mpsflow-args... LABELS ...): runs the driver into
# out/<name>, then a check script on that output (a second test that needs the first as a fixture).
find_program(MPSFLOW_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
function(mpsflow_case_test)
  cmake_parse_arguments(T "" "NAME;CHECK;TIMEOUT" "ARGS;LABELS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 900)
  endif()
  add_test(NAME ${T_NAME}_run COMMAND mpsflow ${T_ARGS} --set Output/Directory=out/${T_NAME}
           --set "Output/Progress Interval=30" WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(${T_NAME}_run PROPERTIES FIXTURES_SETUP ${T_NAME} LABELS "${T_LABELS}"
                       ENVIRONMENT "${MPSFLOW_TEST_ENV}" TIMEOUT ${T_TIMEOUT})
  separate_arguments(check_args UNIX_COMMAND "${T_CHECK}")
  add_test(NAME ${T_NAME}_check COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/${check_args}
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(${T_NAME}_check PROPERTIES FIXTURES_REQUIRED ${T_NAME} LABELS "${T_LABELS}")
endfunction()

set(tank3 ${CMAKE_SOURCE_DIR}/input/hydrostatic/excited-tank-3d.xml)
set(tank2 ${CMAKE_SOURCE_DIR}/input/hydrostatic/excited-tank-2d.xml)
set(schemes ${CMAKE_SOURCE_DIR}/input/schemes)

# Bad input stops before step 0 with the file, the entry and the valid choices.
add_test(NAME input_rejects_unknown_choice COMMAND mpsflow ${tank3} --set Scheme/Laplacian=HLX
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(input_rejects_unknown_choice PROPERTIES LABELS unit ENVIRONMENT "${MPSFLOW_TEST_ENV}"
  PASS_REGULAR_EXPRESSION "excited-tank-3d.xml.*HLX.*Laplacian.*standard")
add_test(NAME input_rejects_out_of_range COMMAND mpsflow ${tank3} --set "Scheme/Free Surface Beta=1.5"
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(input_rejects_out_of_range PROPERTIES LABELS unit ENVIRONMENT "${MPSFLOW_TEST_ENV}"
  PASS_REGULAR_EXPRESSION "Free Surface Beta")
add_test(NAME input_rejects_unknown_entry COMMAND mpsflow ${tank3} --set Time/Timestep=0.1
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(input_rejects_unknown_entry PROPERTIES LABELS unit ENVIRONMENT "${MPSFLOW_TEST_ENV}"
  PASS_REGULAR_EXPRESSION "Timestep.*valid entries.*Time Step")
add_test(NAME input_rejects_unknown_belos_solver COMMAND mpsflow ${tank3} "--set" "Linear Solver/Solver=CGX"
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(input_rejects_unknown_belos_solver PROPERTIES LABELS unit ENVIRONMENT "${MPSFLOW_TEST_ENV}"
  PASS_REGULAR_EXPRESSION "CGX.*not a Belos solver.*Valid choices")
# The lattice-stability analysis behind the CMPS gradient radius: a cubic lattice under the gradient's repulsive
# pair forces is unstable in shear at re = 2.1 d0 and stable at 1.45 and 1.47 d0, in 2D and 3D (doc/theory.md).
add_test(NAME lattice_stability COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/lattice_stability.py --check)
set_tests_properties(lattice_stability PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "PASS" FAIL_REGULAR_EXPRESSION "FAIL")
# The same analysis for the Wendland-derived gradient weight (Scheme/Gradient Kernel = wendland): stable at the
# paper's 2.1 d0 in 3D and at 2.0 d0 in 2D and 3D, and at 2.1 d0 in 2D within 1/100 of the standard weight's
# eigenvalue (measured 6.5e-4 against 0.219).
add_test(NAME lattice_stability_wendland COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/lattice_stability.py
         --kernel wendland --check)
set_tests_properties(lattice_stability_wendland PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "PASS"
                     FAIL_REGULAR_EXPRESSION "FAIL")
# A name with a '/' of its own resolves (here it is then out of range, which names it).
add_test(NAME input_set_slashed_name COMMAND mpsflow ${tank3} --set "Scheme/Gradient re/d0=7"
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(input_set_slashed_name PROPERTIES LABELS unit ENVIRONMENT "${MPSFLOW_TEST_ENV}"
  PASS_REGULAR_EXPRESSION "Gradient re/d0.*7")
# Entries valid alone that do nothing together stop the run too, naming both.
add_test(NAME input_rejects_ecs_without_hs COMMAND mpsflow ${tank3} --set Scheme/Source=standard
         "--set" "Scheme/Error Compensating Source=true" WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(input_rejects_ecs_without_hs PROPERTIES LABELS unit ENVIRONMENT "${MPSFLOW_TEST_ENV}"
  PASS_REGULAR_EXPRESSION "excited-tank-3d.xml.*Error Compensating Source.*Source = standard.*valid")
add_test(NAME input_rejects_offset_in_ppe_without_cmps COMMAND mpsflow ${tank3} --set Scheme/Gradient=standard
         "--set" "Scheme/CMPS Offset In PPE=true" WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(input_rejects_offset_in_ppe_without_cmps PROPERTIES LABELS unit ENVIRONMENT "${MPSFLOW_TEST_ENV}"
  PASS_REGULAR_EXPRESSION "excited-tank-3d.xml.*CMPS Offset In PPE.*Gradient = standard.*valid")
add_test(NAME input_rejects_standard_offset_without_standard COMMAND mpsflow ${tank3}
         "--set" "Scheme/Standard Offset In PPE=true" WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(input_rejects_standard_offset_without_standard PROPERTIES LABELS unit ENVIRONMENT "${MPSFLOW_TEST_ENV}"
  PASS_REGULAR_EXPRESSION "excited-tank-3d.xml.*Standard Offset In PPE.*Gradient = CMPS.*valid")
add_test(NAME input_rejects_standard_offset_hydrostatic_surface COMMAND mpsflow ${tank3} --set Scheme/Gradient=standard
         "--set" "Scheme/Standard Offset In PPE=true" "--set" "Scheme/Free Surface Pressure=hydrostatic"
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(input_rejects_standard_offset_hydrostatic_surface PROPERTIES LABELS unit ENVIRONMENT "${MPSFLOW_TEST_ENV}"
  PASS_REGULAR_EXPRESSION "excited-tank-3d.xml.*Standard Offset In PPE.*Free Surface Pressure = hydrostatic.*valid")
# Geometry that would run silently wrong is refused before any output exists, naming the entry.
foreach(case
    "missing_scene|${CMAKE_SOURCE_DIR}/test/data/hostile/no-scene.xml|Dimension=2|no .Scene. sublist"
    "negative_tank|${tank2}|Scene/Tank/Size={0.18,-0.1}|Scene/Tank/Size.* must be positive.*y = -0.1"
    "inverted_water|${tank2}|Scene/Water/Upper Corner={0.18,-0.05}|Scene/Water.*Upper Corner must exceed Lower Corner"
    "water_outside_tank|${tank2}|Scene/Water/Upper Corner={0.5,0.16}|Scene/Water.* lies outside the tank.*x: 0 to 0.5"
    "no_fluid|${tank2}|Scene/Particle Spacing=1|Particle Spacing.* = 1 m is larger than .Scene/Water.*no fluid"
    "probe_outside|${tank2}|Probes/A/Position={5.0,0.05}|Probes/A/Position.* lies outside the tank.*= 5 m"
    "negative_speed_limit|${tank2}|Time/Maximum Fluid Speed=-1|\"Time/Maximum Fluid Speed\" = -1 is out of range; valid: 0 to"
    "memory|${tank2}|Scene/Particle Spacing=1e-5|about .* particles .* need an estimated .* GB, more than the .* GB available.*--ignore-memory-limit")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 file)
  list(GET parts 2 setting)
  list(GET parts 3 expect)
  add_test(NAME input_rejects_${name} COMMAND mpsflow ${file} "--set" "${setting}"
           "--set" "Output/Directory=${CMAKE_BINARY_DIR}/out/rejected_${name}" WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(input_rejects_${name} PROPERTIES LABELS unit ENVIRONMENT "${MPSFLOW_TEST_ENV}"
    PASS_REGULAR_EXPRESSION "${expect}")
endforeach()
# Several ranks: a bad case is refused by rank 0 alone, once, before anything is built or written.
add_test(NAME mpi_input_rejected_once
         COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe --bind-to none $<TARGET_FILE:mpsflow>
                 ${tank3} "--set" "Scheme/Laplacian=HLX" "--set" "Output/Directory=${CMAKE_BINARY_DIR}/out/mpi_rejected"
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(mpi_input_rejected_once PROPERTIES LABELS "unit;mpi" ENVIRONMENT "${MPSFLOW_MPI_TEST_ENV}"
  PASS_REGULAR_EXPRESSION "excited-tank-3d.xml[^\n]*invalid case parameters[^\n]*HLX[^\n]*standard"
  FAIL_REGULAR_EXPRESSION "invalid case parameters.*invalid case parameters")
# A pressure kick stops the run (Time/Maximum Fluid Speed) instead of holding the Courant step at microseconds:
# the 2D column's front passes 1.5 m/s at t = 0.072 s (step 144; steps.csv's max_speed 1.4994 at step 143), and the
# run must fail there naming the particle, its speed and the parameter (without the check it runs on to 1.21 s).
add_test(NAME speed_limit_stops_kicked_run
         COMMAND mpsflow ${CMAKE_SOURCE_DIR}/input/dambreak/column-2d.xml "--set" "Time/Maximum Fluid Speed=1.5"
                 "--set" "Output/Directory=${CMAKE_BINARY_DIR}/out/speed_limit" WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(speed_limit_stops_kicked_run PROPERTIES LABELS unit ENVIRONMENT "${MPSFLOW_TEST_ENV}"
  PASS_REGULAR_EXPRESSION "run failed: blow-up at step [0-9]+ \\(t = 0\\.0[0-9]+ s\\): particle id [0-9]+ at [^\n]* and \\|u\\| = 1\\.5[0-9]* m/s is faster than Time/Maximum Fluid Speed = 1.5 m/s")
add_test(NAME input_print_valid_params COMMAND mpsflow --print-valid-params WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(input_print_valid_params PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "Free Surface Beta.*Courant Number")

# ---------------------------------------------------------------- verification: the hydrostatic tank
# At rest (constant g) for 0.3 s: pressure within 3 % RMS (of rho g h) of rho g (h - z) below the top layer
# (measured 1.5 % in 3D, 4.0 % in 2D where Table 1's HL is 1.5x too stiff: doc/theory.md), and the fluid
# nearly still: RMS speed below 5 % of sqrt(g h) (measured 2.6 %, 1.7 % in 2D).
mpsflow_case_test(NAME tank_at_rest_3d LABELS verification
  ARGS ${tank3} --scheme ${schemes}/mps-hs-hl.xml --set Scene/Gravity/Type=constant "--set" "Time/End Time=0.3"
       "--set" "Output/Snapshot Interval=0.1"
  CHECK "scripts/check_rest.py out/tank_at_rest_3d --max-rms 0.03 --max-rms-speed 0.05")
mpsflow_case_test(NAME tank_at_rest_2d LABELS verification
  ARGS ${tank2} --scheme ${schemes}/mps-hs-hl.xml --set Scene/Gravity/Type=constant "--set" "Time/End Time=0.3"
       "--set" "Output/Snapshot Interval=0.1"
  CHECK "scripts/check_rest.py out/tank_at_rest_2d --max-rms 0.06 --max-rms-speed 0.05")

# Still water for seconds, with each tank case's default scheme (CMPS-HS-HL at re = 2.1 d0 with the Wendland
# gradient weight, beta 0.95, viscosity 1e-3 m^2/s, collisions, the hydrostatic free-surface value and density
# relaxation 0.01; doc/validation.md "Still water"). The run itself fails if a fluid particle crosses a wall or anything turns non-finite. The stability
# issue's targets, asserted as they are: no particle lost, RMS speed < 0.5 % of sqrt(g h), RMS pressure error
# < 2 % of rho g h. Measured with the default since the Wendland weight (input/schemes/cmps-hs-hl-wendland.xml,
# re = 2.1 d0; ctest, 1 thread): 2D regular 10 s: speed 5.2e-4, pressure 0.82 %; 2D irregular 10 s: 4.9e-4,
# 1.04 %; 3D regular 2 s: 8.4e-6, 0.04 %; 3D irregular 2 s: 1.1e-5, 0.04 %. With the default before
# (cmps-hs-hl-lattice.xml, re = 1.47 d0): 2D 2.1e-7 / 0.10 %, 2D irregular 2.2e-6 / 0.10 %, 3D irregular 10 s
# 5.9e-5 / 0.03 %: stiller at rest, but 0.39 on the excited tank's irregular start.
mpsflow_case_test(NAME still_water_2d_10s LABELS verification TIMEOUT 600
  ARGS ${tank2} --set Scene/Gravity/Type=constant "--set" "Time/End Time=10" "--set" "Output/Snapshot Interval=1"
  CHECK "scripts/check_rest.py out/still_water_2d_10s --until 10 --no-loss --max-rms-speed 0.005 --max-rms 0.02")
mpsflow_case_test(NAME still_water_2d_10s_irregular LABELS verification TIMEOUT 600
  ARGS ${tank2} --set Scene/Gravity/Type=constant --set Scene/Perturbation/Enabled=true "--set" "Time/End Time=10"
       "--set" "Output/Snapshot Interval=1"
  CHECK "scripts/check_rest.py out/still_water_2d_10s_irregular --until 10 --no-loss --max-rms-speed 0.005 --max-rms 0.02")
mpsflow_case_test(NAME still_water_3d_2s LABELS verification TIMEOUT 900
  ARGS ${tank3} --set Scene/Gravity/Type=constant "--set" "Time/End Time=2" "--set" "Output/Snapshot Interval=0.5"
  CHECK "scripts/check_rest.py out/still_water_3d_2s --until 2 --no-loss --max-rms-speed 0.005 --max-rms 0.02")
mpsflow_case_test(NAME still_water_3d_2s_irregular LABELS verification TIMEOUT 900
  ARGS ${tank3} --set Scene/Gravity/Type=constant --set Scene/Perturbation/Enabled=true "--set" "Time/End Time=2"
       "--set" "Output/Snapshot Interval=0.5"
  CHECK "scripts/check_rest.py out/still_water_3d_2s_irregular --until 2 --no-loss --max-rms-speed 0.005 --max-rms 0.02")
# The paper's p = 0 on the free surface, the lattice-stable scheme otherwise (the tank cases' default before the
# Wendland weight, with which this comparison was measured): the top layer sinks (half the support) and the
# pressure falls 10 % below hydrostatic within 3 s (measured 11.0 %); asserted above 5 %, so that the test fails
# if the two rules stop differing (the comparison is the evidence for the hydrostatic rule). With the default now
# (cmps-hs-hl-wendland.xml) p = 0 gives 4.4 % at 3 s against 0.8 % at 10 s with the hydrostatic value.
mpsflow_case_test(NAME still_water_2d_surface_zero LABELS verification TIMEOUT 600
  ARGS ${tank2} --scheme ${schemes}/cmps-hs-hl-lattice.xml --set Scene/Gravity/Type=constant "--set" "Time/End Time=3"
       "--set" "Output/Snapshot Interval=1"
       "--set" "Scheme/Free Surface Pressure=zero" "--set" "Scheme/Density Relaxation=0"
  CHECK "scripts/check_rest.py out/still_water_2d_surface_zero --until 3 --no-loss --min-rms 0.05")

# The energy budget (Output/Energy Budget, scripts/energy_budget.py; doc/theory.md "Where the standard gradient's
# energy comes from"). Still water in 2D with the standard gradient (MPS-HS-HL, no viscosity) to 0.95 s, before its
# blow-up (at 1.14 s on 2 threads, 2.18 s on 1: the order of the sums differs): the mechanical energy's change
# equals the pressure's work (measured to 0.4-0.9 % of the largest cumulative work; asserted 2 %), and from about
# 0.65 s the work of the pair scalar's asymmetric part, -(p_i + pmin_i) sum r/r^2 w, is the only positive term
# (measured at 0.95 s on 2 threads: +0.49 J/m against E - E(0) = +0.02 J/m; the antisymmetric part -0.46).
# With CMPS (its pair scalar p_i + p_j) the rest is zero to round-off and the energy only falls (measured -0.60 /
# -0.58 J/m in 3 s on 2 / 1 threads, closure 0.45 %): the budget's split is right only if
# Operators::antisymmetric_gradient is CMPS's form. That run has CMPS's term in the PPE: without it this tank's
# survival at rest is the rounding's luck (with CG's product in four partial sums, CrsOperator, a particle leaves
# at 0.79 s on 2 threads and the run blows up at 0.60 s on 1; the build before held 3 s on both, -1.2 J/m, closure
# 0.3 %), and a particle that leaves takes its energy out of the budget. (The standard gradient's blow-up times
# above are of that build.)
mpsflow_case_test(NAME energy_budget_2d_standard_gradient LABELS verification TIMEOUT 300
  ARGS ${tank2} --scheme ${schemes}/mps-hs-hl.xml --set Scene/Gravity/Type=constant "--set" "Time/End Time=0.95"
       "--set" "Output/Snapshot Interval=0" "--set" "Output/Energy Budget=true"
  CHECK "scripts/energy_budget.py out/energy_budget_2d_standard_gradient --max-closure 0.02 --expect-injection")
mpsflow_case_test(NAME energy_budget_2d_cmps LABELS verification TIMEOUT 300
  ARGS ${tank2} --scheme ${schemes}/cmps-hs-hl.xml --set Scene/Gravity/Type=constant "--set" "Time/End Time=3"
       "--set" "Scheme/CMPS Offset In PPE=true" "--set" "Output/Snapshot Interval=0" "--set" "Output/Energy Budget=true"
  CHECK "scripts/energy_budget.py out/energy_budget_2d_cmps --max-closure 0.02 --expect-no-rest")

# A lifted gate (Scene/Gate) on the 2D slice of SPHERIC Test 2, d0 = 0.02 m, 1.5 m/s, to 0.3 s: the gate's
# particles rise by exactly Speed t with the velocity Speed, no fluid particle gets inside the moving gate, and
# the water runs out under it (test/scripts/check_gate.py; doc/validation.md "The early front").
mpsflow_case_test(NAME gate_dam_break_2d LABELS verification TIMEOUT 300
  ARGS ${CMAKE_SOURCE_DIR}/input/dambreak/column-2d.xml --overlay ${CMAKE_SOURCE_DIR}/input/dambreak/spheric-slice-2d.xml
       --overlay ${CMAKE_SOURCE_DIR}/input/dambreak/spheric-slice-2d-gate.xml "--set" "Time/End Time=0.3"
       "--set" "Output/Snapshot Interval=0.02"
  CHECK "test/scripts/check_gate.py out/gate_dam_break_2d")

# The release (doc/validation.md, "The release"): the column's acceleration at its sixth step against potential flow
# (scripts/release_acceleration.py, the exact series). With the surface value from the pressure's own slope
# (Free Surface Pressure = gradient) the face layer gets 1.02 (2D) / 1.01 (3D) of the exact a_s (measured;
# asserted 0.95-1.05) and the whole column is within 1.7 % / 2.9 % of g (asserted 2.5 % / 4 %); with the paper's
# p = 0 the face gets 0.76 / 0.81 (asserted below 0.85: the cut support's half gradient, which the check must see).
# Inside, every rule is within 1.1 % of g (asserted 2 %): the coarse 3D reservoir was at 51 % of g before its back
# wall was put one spacing from the water (a tank of 80.5 d0; test_scene.cpp).
foreach(rule gradient zero)
  if(rule STREQUAL gradient)
    set(face2 "--min-face-ratio 0.95 --max-face-ratio 1.05 --max-rms 0.025")
    set(face3 "--min-face-ratio 0.95 --max-face-ratio 1.05 --max-rms 0.04")
  else()
    set(face2 "--max-face-ratio 0.85")
    set(face3 "--max-face-ratio 0.85")
  endif()
  mpsflow_case_test(NAME release_2d_${rule} LABELS verification TIMEOUT 120
    ARGS ${CMAKE_SOURCE_DIR}/input/dambreak/column-2d.xml "--set" "Scheme/Free Surface Pressure=${rule}"
         "--set" "Time/Maximum Steps=6" "--set" "Output/Snapshot Interval=1e-9"
    CHECK "scripts/release_acceleration.py out/release_2d_${rule} --step 6 ${face2} --max-interior-rms 0.02")
  mpsflow_case_test(NAME release_3d_${rule} LABELS verification TIMEOUT 120
    ARGS ${CMAKE_SOURCE_DIR}/input/dambreak/spheric-test2.xml --overlay ${CMAKE_SOURCE_DIR}/input/dambreak/coarse.xml
         "--set" "Scheme/Free Surface Pressure=${rule}" "--set" "Time/Maximum Steps=6" "--set" "Output/Snapshot Interval=1e-9"
    CHECK "scripts/release_acceleration.py out/release_3d_${rule} --step 6 ${face3} --max-interior-rms 0.02")
endforeach()

# The 2D dam break (Koshizuka & Oka's column, a = 0.146 m, d0 = 4 mm) with its default CMPS-HS-HL + DS + the CMPS term in the PPE to
# t sqrt(g/a) = 10 (1.21 s): no blow-up (the run fails on one), the front reaches the far wall. The front runs
# ahead of Martin & Moyce by 13-19 % up to the wall (target 5 %, not met; doc/validation.md); asserted below 25 %.
# The difference is a constant clock offset: with the best shift dT (0.28-0.30 in T) the largest error is 1.3-2.2 %
# (measured), asserted below 5 % with dT in 0..0.5 (MPS + DS, whose front runs away, fails it: 13 % at dT = 0.57).
mpsflow_case_test(NAME dam_break_2d LABELS verification TIMEOUT 900
  ARGS ${CMAKE_SOURCE_DIR}/input/dambreak/column-2d.xml
  CHECK "scripts/surge_front.py out/dam_break_2d --max-error 0.25 --max-shifted-error 0.05")

# The case's default has CMPS's term in the PPE (Scheme/CMPS Offset In PPE, doc/theory.md). With a skin of 0.5 d0
# (the same lists, another summation order): the round-off variant in which the scheme without the term blew up at
# t = 0.258 s (a two-particle droplet at the far wall, doc/validation.md); with it the run reaches t sqrt(g/a) = 10
# (measured: front 18.8 %). And CMPS-HS + DS, which without the term blows up at t = 0.99 s (p = 2.8e6 Pa; measured
# with it: completed, front 20.9 %).
mpsflow_case_test(NAME dam_break_2d_offset_in_ppe LABELS verification TIMEOUT 900
  ARGS ${CMAKE_SOURCE_DIR}/input/dambreak/column-2d.xml --set "Scheme/CMPS Offset In PPE=true"
       --set "Neighbor Search/Skin=0.5"
  CHECK "scripts/surge_front.py out/dam_break_2d_offset_in_ppe --max-error 0.25 --max-shifted-error 0.05")
mpsflow_case_test(NAME dam_break_2d_cmps_hs LABELS verification TIMEOUT 900
  ARGS ${CMAKE_SOURCE_DIR}/input/dambreak/column-2d.xml --scheme ${schemes}/cmps-hs.xml
       --set "Scheme/Dynamic Stabilization/Enabled=true" --set "Scheme/CMPS Offset In PPE=true"
  CHECK "scripts/surge_front.py out/dam_break_2d_cmps_hs --max-error 0.25 --max-shifted-error 0.05")

# The same dam break with Verlet lists (skin 1 d0): every step's lists checked against brute force (a list that
# differs fails the run at that step), the run completes, and at least half of the steps reuse their candidates
# (measured: 2499 of 4000; at Courant 0.2 the fastest particle moves 0.2 d0 a step, so a skin of 0.3 d0 rebuilds
# nearly every step).
mpsflow_case_test(NAME verlet_dam_break_2d LABELS verification TIMEOUT 900
  ARGS ${CMAKE_SOURCE_DIR}/input/dambreak/column-2d.xml --set "Neighbor Search/Skin=1.0"
       --set "Neighbor Search/Verify Lists=true" --set "Output/Snapshot Interval=0.05"
  CHECK "test/scripts/check_lists.py out/verlet_dam_break_2d --min-reuse 0.5")

# The paper's excited tank at its resolution (d0 = 0.01 m, dt = 1e-3 s) to t = 0.245 s, RMS error of p at A
# over (rho g h_A). Standard gradient + HS + HL: below 10 % on the regular start (measured 4.2 %), below 15 % on
# the irregular one (measured 11.3 %: the +-0.05 d0 displacements are never corrected by HS, which sees only
# velocities). CMPS-HS-HL (the consistent, antisymmetric gradient) destabilises from t ~ 0.08 s
# (doc/validation.md): asserted below 3 % up to t = 0.08 s (measured 1.2 %), and that it runs to 0.245 s
# without a blow-up with the collision model on (without it the run measured here ends at t = 0.248 s).
mpsflow_case_test(NAME excited_tank_3d_mps_hs_hl_regular LABELS verification
  ARGS ${tank3} --scheme ${schemes}/mps-hs-hl.xml "--set" "Time/End Time=0.245" "--set" "Output/Snapshot Interval=0"
  CHECK "scripts/check_hydrostatic.py out/excited_tank_3d_mps_hs_hl_regular --until 0.245 --max-rms 0.10")
mpsflow_case_test(NAME excited_tank_3d_mps_hs_hl_irregular LABELS verification
  ARGS ${tank3} --scheme ${schemes}/mps-hs-hl.xml --set Scene/Perturbation/Enabled=true
       "--set" "Time/End Time=0.245" "--set" "Output/Snapshot Interval=0"
  CHECK "scripts/check_hydrostatic.py out/excited_tank_3d_mps_hs_hl_irregular --until 0.245 --max-rms 0.15")
# The paper's CMPS-HS-HL with the gradient radius in the lattice-stable window (input/hydrostatic/lattice-stable-
# gradient.xml: re = 1.47 d0 (1.45 before this stop: the numbers below were measured there), collisions, the hydrostatic free-surface value, density relaxation 0.01;
# doc/theory.md). Regular start: the stability issue's target is 3 % to 0.245 s; measured 0.0034 (3D) and 0.0068
# (2D; with p = 0 on the free surface 0.015 and 0.035), asserted below 0.01 and 0.02 (about three times: OpenMP
# reductions and the collision order make runs differ slightly). Irregular start: the initial disorder is a compression the
# first period spends (the paper says so of both its schemes), and from the upturn of the designed acceleration
# (0.147 s) the disordered set is no longer protected by the lattice argument; asserted over 0.02-0.147 s below
# 0.12 (measured 0.105 at re = 1.47 d0, 0.083 at 1.45: the larger second-shell weight kicks the disordered start
# harder, while at rest 1.47 holds it and 1.45 does not). With the case's own re = 2.1 d0 CMPS-HS-HL is 0.49 to 0.245 s (doc/validation.md).
set(lattice ${CMAKE_SOURCE_DIR}/input/hydrostatic/lattice-stable-gradient.xml)
mpsflow_case_test(NAME excited_tank_3d_cmps_hs_hl_regular LABELS verification
  ARGS ${tank3} --scheme ${schemes}/cmps-hs-hl.xml --overlay ${lattice} "--set" "Time/End Time=0.245"
       "--set" "Output/Snapshot Interval=0"
  CHECK "scripts/check_hydrostatic.py out/excited_tank_3d_cmps_hs_hl_regular --until 0.245 --max-rms 0.01")
mpsflow_case_test(NAME excited_tank_3d_cmps_hs_hl_irregular LABELS verification
  ARGS ${tank3} --scheme ${schemes}/cmps-hs-hl.xml --overlay ${lattice} --set Scene/Perturbation/Enabled=true
       "--set" "Time/End Time=0.147" "--set" "Output/Snapshot Interval=0"
  CHECK "scripts/check_hydrostatic.py out/excited_tank_3d_cmps_hs_hl_irregular --since 0.02 --until 0.147 --max-rms 0.12")
mpsflow_case_test(NAME excited_tank_2d_cmps_hs_hl_regular LABELS verification
  ARGS ${tank2} --scheme ${schemes}/cmps-hs-hl.xml --overlay ${lattice} "--set" "Time/End Time=0.245"
       "--set" "Output/Snapshot Interval=0"
  CHECK "scripts/check_hydrostatic.py out/excited_tank_2d_cmps_hs_hl_regular --until 0.245 --max-rms 0.02")
# The paper's radius, re = 2.1 d0, with the gradient's pair weight of Wendland's C2 function
# (input/hydrostatic/wendland-gradient.xml; doc/theory.md): the lattice that the standard weight shears apart
# (0.45 to 0.245 s in 3D) holds. Regular start, stability issue's target 3 %: measured 0.0029 (3D) and 0.0049
# (2D), asserted below 0.01 and 0.015 (about three times, as above). With this overlay alone the irregular start
# is not held better than at re = 1.47 d0 (0.40 and 0.43 to 0.245 s; doc/validation.md); the tank default below
# adds the two entries that hold it.
set(wendland ${CMAKE_SOURCE_DIR}/input/hydrostatic/wendland-gradient.xml)
mpsflow_case_test(NAME excited_tank_3d_cmps_hs_hl_re21_wendland LABELS verification
  ARGS ${tank3} --scheme ${schemes}/cmps-hs-hl.xml --overlay ${wendland} "--set" "Time/End Time=0.245"
       "--set" "Output/Snapshot Interval=0"
  CHECK "scripts/check_hydrostatic.py out/excited_tank_3d_cmps_hs_hl_re21_wendland --until 0.245 --max-rms 0.01")
mpsflow_case_test(NAME excited_tank_2d_cmps_hs_hl_re21_wendland LABELS verification
  ARGS ${tank2} --scheme ${schemes}/cmps-hs-hl.xml --overlay ${wendland} "--set" "Time/End Time=0.245"
       "--set" "Output/Snapshot Interval=0"
  CHECK "scripts/check_hydrostatic.py out/excited_tank_2d_cmps_hs_hl_re21_wendland --until 0.245 --max-rms 0.015")
# The tank cases' default (input/schemes/cmps-hs-hl-wendland.xml: the Wendland weight at re = 2.1 d0 with beta
# 0.95, a numerical viscosity of 1e-3 m^2/s, the hydrostatic free-surface value, density relaxation 0.01 and
# collisions) against the stability issue's targets as they are: 3 % on the regular start, 6 % on the irregular
# one, to 0.245 s. Measured: 3D 0.0029 / 0.041 (seeds 7 and 99: 0.042, 0.044), 2D 0.0040 / 0.043; the regular
# starts asserted at about three times (0.01, 0.015), the irregular ones at the target.
function(excited_tank_default_test dim start max_rms)
  set(perturb false)
  if(start STREQUAL irregular)
    set(perturb true)
  endif()
  set(name excited_tank_${dim}_default_${start})
  mpsflow_case_test(NAME ${name} LABELS verification
    ARGS ${CMAKE_SOURCE_DIR}/input/hydrostatic/excited-tank-${dim}.xml "--set" "Scene/Perturbation/Enabled=${perturb}"
         "--set" "Time/End Time=0.245" "--set" "Output/Snapshot Interval=0"
    CHECK "scripts/check_hydrostatic.py out/${name} --until 0.245 --max-rms ${max_rms}")
endfunction()
excited_tank_default_test(3d regular 0.01)
excited_tank_default_test(3d irregular 0.06)
excited_tank_default_test(2d regular 0.015)
excited_tank_default_test(2d irregular 0.06)
# The overlay with the standard weight instead (re = 2.1 d0, all its other entries kept) fails: measured 0.4785,
# so the overlay's test above is the weight's: asserted above 0.2.
mpsflow_case_test(NAME excited_tank_3d_cmps_hs_hl_re21_standard_kernel LABELS verification
  ARGS ${tank3} --scheme ${schemes}/cmps-hs-hl.xml --overlay ${wendland} "--set" "Scheme/Gradient Kernel=standard"
       "--set" "Time/End Time=0.245" "--set" "Output/Snapshot Interval=0"
  CHECK "scripts/check_hydrostatic.py out/excited_tank_3d_cmps_hs_hl_re21_standard_kernel --until 0.245 --min-rms 0.2")
mpsflow_case_test(NAME excited_tank_2d_mps_hs_hl_regular LABELS verification
  ARGS ${tank2} --scheme ${schemes}/mps-hs-hl.xml "--set" "Time/End Time=0.245" "--set" "Output/Snapshot Interval=0"
  CHECK "scripts/check_hydrostatic.py out/excited_tank_2d_mps_hs_hl_regular --until 0.245 --max-rms 0.10")

# CG + Chebyshev with the Gershgorin bound lambda_max = 2 (input/solvers/cg-chebyshev.xml; doc/performance.md):
# with Ifpack2's own eigenvalue estimate the coarse dam break broke down at step 35 (non-positive p^T A p), so its
# run to 0.2 s (about 100 steps) fails without the bound; and the solution is CG + Jacobi's: the excited tank's
# probe A (non-zero from the first step; the dam break's probes are 0 before the impact) over 100 steps within
# 1e-4 of its scale, both solved to 1e-8.
add_test(NAME chebyshev_bound_dam_break COMMAND mpsflow ${CMAKE_SOURCE_DIR}/input/dambreak/spheric-test2.xml
         --overlay ${CMAKE_SOURCE_DIR}/input/dambreak/coarse.xml --scheme ${schemes}/mps-hs-hl.xml
         --set Scheme/Collision/Enabled=true "--set" "Time/End Time=0.2" "--set" "Output/Snapshot Interval=0"
         --solver ${CMAKE_SOURCE_DIR}/input/solvers/cg-chebyshev.xml --set Output/Directory=out/chebyshev_bound_dam_break
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(chebyshev_bound_dam_break PROPERTIES LABELS verification ENVIRONMENT "${MPSFLOW_TEST_ENV}"
                     TIMEOUT 300)
foreach(p cg-jacobi cg-chebyshev)
  add_test(NAME chebyshev_bound_tank_${p} COMMAND mpsflow ${tank3} "--set" "Time/End Time=0.1"
           "--set" "Output/Snapshot Interval=0" --solver ${CMAKE_SOURCE_DIR}/input/solvers/${p}.xml
           --set Output/Directory=out/chebyshev_bound_tank_${p} WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(chebyshev_bound_tank_${p} PROPERTIES FIXTURES_SETUP chebyshev_bound_tank_${p}
                       LABELS verification ENVIRONMENT "${MPSFLOW_TEST_ENV}" TIMEOUT 300)
endforeach()
add_test(NAME chebyshev_bound_tank_same COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/compare_runs.py
         out/chebyshev_bound_tank_cg-jacobi out/chebyshev_bound_tank_cg-chebyshev --steps 100 --probe-tol 1e-4
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(chebyshev_bound_tank_same PROPERTIES
                     FIXTURES_REQUIRED "chebyshev_bound_tank_cg-jacobi;chebyshev_bound_tank_cg-chebyshev" LABELS verification)

# CG + MueLu smoothed aggregation (input/solvers/cg-muelu.xml; doc/performance.md, "A multigrid preconditioner (MueLu), and the cost against N"): a new
# hierarchy every step must give CG + Jacobi's solution (the tank's probe A over 100 steps within 1e-4 of its
# scale, both to 1e-8), CG must not break down on the coarse dam break through its impact (with MueLu's
# Chebyshev smoother and its own lambda_max estimates it did at step 64: non-positive p^H A p), and on 2 ranks
# (uncoupled aggregation per rank; Amesos2's KLU2 as the coarse solver failed there) the same solution to the
# PPE tolerance.
add_test(NAME muelu_tank COMMAND mpsflow ${tank3} "--set" "Time/End Time=0.1" "--set" "Output/Snapshot Interval=0"
         --solver ${CMAKE_SOURCE_DIR}/input/solvers/cg-muelu.xml --set Output/Directory=out/muelu_tank
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(muelu_tank PROPERTIES FIXTURES_SETUP muelu_tank LABELS verification
                     ENVIRONMENT "${MPSFLOW_TEST_ENV}" TIMEOUT 300)
add_test(NAME muelu_tank_same COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/compare_runs.py
         out/chebyshev_bound_tank_cg-jacobi out/muelu_tank --steps 100 --probe-tol 1e-4
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(muelu_tank_same PROPERTIES FIXTURES_REQUIRED "chebyshev_bound_tank_cg-jacobi;muelu_tank"
                     LABELS verification)
# The dam break runs the case's own scheme (CMPS-HS-HL + collisions + CMPS's term in the PPE): without the term
# (--scheme cmps-hs-hl.xml) the run is not stable whatever the preconditioner (doc/validation.md, "Five perturbed
# starts"; "The coarse runs without CMPS's term"): on CI it blew up at t = 0.493 s with MueLu on 2 threads, whose
# set-up is not bitwise repeatable, and on 1 thread 2 of 8 PPE tolerances (7e-7 to 8e-6) blew up before 0.7 s;
# with the term all 8 reached 1.0 s (bash scripts/spheric_roundoff.sh case-muelu --solver input/solvers/cg-muelu.xml).
add_test(NAME muelu_dam_break COMMAND mpsflow ${CMAKE_SOURCE_DIR}/input/dambreak/spheric-test2.xml
         --overlay ${CMAKE_SOURCE_DIR}/input/dambreak/coarse.xml "--set" "Time/End Time=0.5" "--set" "Output/Snapshot Interval=0"
         --solver ${CMAKE_SOURCE_DIR}/input/solvers/cg-muelu.xml
         "--set" "Linear Solver/Solver Parameters/Convergence Tolerance=1e-6" --set Output/Directory=out/muelu_dam_break
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(muelu_dam_break PROPERTIES LABELS verification ENVIRONMENT "${MPSFLOW_TEST_ENV}" TIMEOUT 600)
# Preconditioner Reuse (doc/performance.md, "A hierarchy that serves several steps"): MueLu's hierarchy built at
# one step serves the next 19 through the particle ids of their rows. The tank's probe A over 100 steps within
# 1e-4 of CG + Jacobi's (both to 1e-8), 90 % of the solves reused (measured 95 %: 5 builds in 100 steps); the
# coarse dam break (the case's scheme) through its impact with every solve converged and most reused; 1 and 2 ranks
# the same to the tolerance (the ids map rows on each rank; a particle that changed rank gets Jacobi).
# The 3D tank to 0.1 s with a kept preconditioner (SOLVER and its extra arguments): NAME runs it, NAME_same holds its
# probe A over 100 steps within 1e-4 of CG + Jacobi's, NAME_reused asserts that at least 90 % of its solves reused one.
function(muelu_reuse_tank_tests name solver)
  add_test(NAME ${name} COMMAND mpsflow ${tank3} "--set" "Time/End Time=0.1" "--set" "Output/Snapshot Interval=0"
           --solver ${solver} ${ARGN} --set Output/Directory=out/${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES FIXTURES_SETUP ${name} LABELS verification
                       ENVIRONMENT "${MPSFLOW_TEST_ENV}" TIMEOUT 300)
  add_test(NAME ${name}_same COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/compare_runs.py
           out/chebyshev_bound_tank_cg-jacobi out/${name} --steps 100 --probe-tol 1e-4
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(${name}_same PROPERTIES FIXTURES_REQUIRED "chebyshev_bound_tank_cg-jacobi;${name}"
                       LABELS verification)
  add_test(NAME ${name}_reused COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/test/scripts/check_reuse.py
           out/${name} --min-share 0.9 WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(${name}_reused PROPERTIES FIXTURES_REQUIRED ${name} LABELS verification)
endfunction()
muelu_reuse_tank_tests(muelu_reuse_tank ${CMAKE_SOURCE_DIR}/input/solvers/cg-muelu.xml
                       "--set" "Linear Solver/Preconditioner Reuse=20")
mpsflow_case_test(NAME muelu_reuse_dam_break LABELS verification TIMEOUT 600
  ARGS ${CMAKE_SOURCE_DIR}/input/dambreak/spheric-test2.xml --overlay ${CMAKE_SOURCE_DIR}/input/dambreak/coarse.xml
       "--set" "Time/End Time=0.5"
       "--set" "Output/Snapshot Interval=0" --solver ${CMAKE_SOURCE_DIR}/input/solvers/cg-muelu.xml
       "--set" "Linear Solver/Solver Parameters/Convergence Tolerance=1e-6" "--set" "Linear Solver/Preconditioner Reuse=20"
  CHECK "test/scripts/check_reuse.py out/muelu_reuse_dam_break --min-share 0.8")
# The reuse preset (input/solvers/cg-muelu-reuse.xml: a hierarchy kept up to 100 solves, one Jacobi sweep by 0.8):
# the tank's probe A as CG + Jacobi's (both to 1e-8) with most solves reused, and the coarse dam break through its
# impact at the preset's own tolerance, every solve converged.
muelu_reuse_tank_tests(muelu_reuse_preset_tank ${CMAKE_SOURCE_DIR}/input/solvers/cg-muelu-reuse.xml
                       "--set" "Linear Solver/Solver Parameters/Convergence Tolerance=1e-8")
mpsflow_case_test(NAME muelu_reuse_preset_dam_break LABELS verification TIMEOUT 600
  ARGS ${CMAKE_SOURCE_DIR}/input/dambreak/spheric-test2.xml --overlay ${CMAKE_SOURCE_DIR}/input/dambreak/coarse.xml
       "--set" "Time/End Time=0.5" "--set" "Output/Snapshot Interval=0"
       --solver ${CMAKE_SOURCE_DIR}/input/solvers/cg-muelu-reuse.xml
  CHECK "test/scripts/check_reuse.py out/muelu_reuse_preset_dam_break --min-share 0.8")
add_test(NAME input_rejects_unknown_muelu_parameter COMMAND mpsflow ${tank3} --solver
         ${CMAKE_SOURCE_DIR}/input/solvers/cg-muelu.xml "--set" "Linear Solver/Preconditioner Parameters/smoother: typo=1"
         --set Output/Directory=out/muelu_reject WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(input_rejects_unknown_muelu_parameter PROPERTIES LABELS unit ENVIRONMENT "${MPSFLOW_TEST_ENV}"
  PASS_REGULAR_EXPRESSION "refuse these settings.*MueLu.*smoother: typo")

# ---------------------------------------------------------------- verification: SPHERIC Test 2, coarse
# The case's own scheme (CMPS-HS-HL + collisions + CMPS's term in the PPE), d0 = 0.04 m to t = 1.0 s (about 25 s
# here). The P1 windows come from its ensemble on the reservoir with its back wall one spacing from the water
# (since the fix of scene_lattice; the windows before were of a reservoir with a free surface on its back): the
# unperturbed start and five seeded perturbed starts (TAG=offset-fixed bash scripts/spheric_ensemble.sh
# cmps-hs-hl 5 coarse --set Scheme/Collision/Enabled=true --set "Scheme/CMPS Offset In PPE=true";
# doc/validation.md), the smoothed peak from their minimum minus one standard deviation to their maximum plus one
# (18.08-24.79 kPa, std 3.37 -> 14.7-28.2 kPa), the first impact over its range widened by three standard
# deviations (0.424-0.435 s, std 0.0046 -> 0.410-0.449 s). Eight round-off variants (PPE tolerance 5e-7 to 8e-6,
# 1 thread: bash scripts/spheric_roundoff.sh case) gave 23.4-25.1 kPa and 0.435 s, all inside. The standard MPS
# (0.464 s, and a P1 impulse of 48 % of the measured) and CMPS-HS-HL without the term (40.3 kPa) fail them. The
# run itself fails on a blow-up (NaN, a particle through a wall, a kick past Time/Maximum Fluid Speed, a PPE that
# does not converge); the check holds the windows that scripts/compare_spheric.py --check-coarse states.
mpsflow_case_test(NAME spheric_test2_coarse LABELS verification
  ARGS ${CMAKE_SOURCE_DIR}/input/dambreak/spheric-test2.xml --overlay ${CMAKE_SOURCE_DIR}/input/dambreak/coarse.xml
  CHECK "scripts/compare_spheric.py out/spheric_test2_coarse out/spheric_test2_coarse --until 1.0 --check-coarse --p1-peak-band 14700 28200 --p1-arrival-window 0.410 0.449")
# The isolated-cluster search runs only where PressurePoisson::cluster_tops finds a row that could top a cluster
# touching no Dirichlet particle (issue 13). ctest runs every case with MPSFLOW_TEST_CLUSTER_SKIP=1, under which
# each run searches anyway and stops where the search pins a cluster the proof had ruled out; these checks read
# the runs' steps.csv: the skip must happen in at least 90 % of the steps (measured: the coarse dam break 97.7 %,
# the 2D column 99.2 %, the 3D tank at rest 100 %); the closed tanks below must pin wherever nothing else is Dirichlet.
foreach(run spheric_test2_coarse dam_break_2d still_water_3d_2s)
  add_test(NAME ${run}_cluster_skip COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/test/scripts/check_cluster_skip.py
           out/${run} --min-skipped 0.9 WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(${run}_cluster_skip PROPERTIES FIXTURES_REQUIRED ${run} LABELS verification)
endforeach()
# Still water in a closed, full tank (no free surface: one cluster, pinned wherever nothing else is Dirichlet, at
# the lowest id within d0/2 of its top, with the cluster's mean source taken out, and under the lid at
# rho |g| re_gradient, so that the lid's extrapolated pressures stay >= 0; PressurePoisson::pin_keys and
# remove_cluster_means, Simulation's pin value). Pinned at its lowest id at 0 with the whole source there, as
# before, the 2D tank blew up at t = 0.03 s (its pressure negative everywhere, which CMPS reads as 0); pinned at
# its top at 0, the 3D tank's top layer came loose under the lid (RMS speed 7e-6 -> 1.2e-3 m/s from 0.7 to 2 s,
# 9e-4 sqrt(g h) at 2 s; transients of 0.12 sqrt(g h) by 4.3 s). Measured now: 2D 10 s RMS speed 5.5e-4 sqrt(g h)
# (bounded near 1e-3 m/s to 20 s), 3D 2 s 5.8e-8 (5e-10 m/s at 4.5 s), the pressure hydrostatic about its level
# to 0.11 % / 0.00 % RMS; the 3D check holds the speed below 1e-5 sqrt(g h), which the pin at 0 fails (9e-4).
# Each run must also have pinned at every step where nothing else is Dirichlet (check_cluster_skip.py
# --pins-where-needed).
mpsflow_case_test(NAME still_water_closed_2d LABELS verification TIMEOUT 600
  ARGS ${tank2} --set Scene/Gravity/Type=constant "--set" "Scene/Tank/Open Top=false"
       "--set" "Scene/Water/Upper Corner={0.18, 0.18}" "--set" "Time/End Time=10" "--set" "Output/Snapshot Interval=1"
  CHECK "scripts/check_rest.py out/still_water_closed_2d --closed --until 10 --no-loss --max-rms-speed 0.005 --max-rms 0.02")
mpsflow_case_test(NAME still_water_closed_3d LABELS verification TIMEOUT 900
  ARGS ${tank3} --set Scene/Gravity/Type=constant "--set" "Scene/Tank/Open Top=false"
       "--set" "Scene/Water/Upper Corner={0.18, 0.18, 0.18}" "--set" "Time/End Time=2" "--set" "Output/Snapshot Interval=1"
  CHECK "scripts/check_rest.py out/still_water_closed_3d --closed --until 2 --no-loss --max-rms-speed 1e-5 --max-rms 0.02")
foreach(run still_water_closed_2d still_water_closed_3d)
  add_test(NAME ${run}_cluster_pins COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/test/scripts/check_cluster_skip.py
           out/${run} --min-skipped 0 --pins-where-needed WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(${run}_cluster_pins PROPERTIES FIXTURES_REQUIRED ${run} LABELS verification)
endforeach()
# The PPE's structure kept while its pattern is (Linear Solver/Keep Structure, LinearSolver): kept and rebuilt,
# the same runs to the bit (probes.csv byte for byte, every step's iterations and residual), on the 2D and 3D tanks
# at rest (kept in 74 % and 99.8 % of the steps, measured), the 3D tank on 2 ranks (the kept structure's Import,
# the decision collective) and the coarse dam break (kept in about 1 % of its steps: there the pattern changes
# at nearly every step, and the stamp must say so).
add_test(NAME keep_structure_tank_2d COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/test/scripts/check_keep_structure.py
         $<TARGET_FILE:mpsflow> out/keep_structure_tank_2d --min-kept 0.5 -- ${tank2} --set Scene/Gravity/Type=constant
         --set "Time/End Time=3" --set "Output/Snapshot Interval=0" WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
add_test(NAME keep_structure_tank_3d COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/test/scripts/check_keep_structure.py
         $<TARGET_FILE:mpsflow> out/keep_structure_tank_3d --min-kept 0.9 -- ${tank3} --set Scene/Gravity/Type=constant
         --set "Time/End Time=0.5" --set "Output/Snapshot Interval=0" WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
add_test(NAME keep_structure_dam_break COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/test/scripts/check_keep_structure.py
         $<TARGET_FILE:mpsflow> out/keep_structure_dam_break --min-kept 0 -- ${CMAKE_SOURCE_DIR}/input/dambreak/spheric-test2.xml
         --overlay ${CMAKE_SOURCE_DIR}/input/dambreak/coarse.xml --set "Time/End Time=0.3" --set "Output/Snapshot Interval=0"
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
# MueLu with "reuse: type" = RP on a kept structure (input/solvers/cg-muelu-rp.xml: its R and P kept, the coarse
# operators recomputed): the set-up
# 57 -> 12 ms a step on the 3D tank at rest at d0 = 5 mm (doc/performance.md); not the same to the bit as a new
# hierarchy every step, so the probes within 1e-5 of their scale (the PPE tolerance's reach, as across ranks).
add_test(NAME keep_structure_muelu_reuse COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/test/scripts/check_keep_structure.py
         $<TARGET_FILE:mpsflow> out/keep_structure_muelu_reuse --min-kept 0.9 --min-reused 0.9 --probe-tol 1e-5 --iteration-slack 2 --
         ${tank3} --set Scene/Gravity/Type=constant --solver ${CMAKE_SOURCE_DIR}/input/solvers/cg-muelu-rp.xml
         --set "Time/End Time=0.3"
         --set "Output/Snapshot Interval=0" WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(keep_structure_tank_2d keep_structure_tank_3d keep_structure_dam_break keep_structure_muelu_reuse PROPERTIES
  LABELS verification ENVIRONMENT "${MPSFLOW_TEST_ENV}" PASS_REGULAR_EXPRESSION "PASS" FAIL_REGULAR_EXPRESSION "FAIL")
add_test(NAME mpi_keep_structure_tank_3d COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/test/scripts/check_keep_structure.py
         $<TARGET_FILE:mpsflow> out/mpi_keep_structure_tank_3d --min-kept 0.9
         "--launch=${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe --bind-to none"
         -- ${tank3} --set Scene/Gravity/Type=constant --set "Time/End Time=0.3" --set "Output/Snapshot Interval=0"
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(mpi_keep_structure_tank_3d PROPERTIES LABELS "mpi;verification" ENVIRONMENT "${MPSFLOW_MPI_TEST_ENV}"
  PROCESSORS 2 PASS_REGULAR_EXPRESSION "PASS" FAIL_REGULAR_EXPRESSION "FAIL")

# MPS-HS-HL (the standard gradient) with the collisions and its own term beside the surface in the PPE (Scheme/Standard
# Offset In PPE, doc/theory.md): without the term 4 of 8 round-off variants blow up by 0.92 s (the MPS-HS-HL
# runs above stop at 0.55 s for that reason); with it 8 of 8 and 5 of 5 perturbed starts reach 1.0 s with no
# particle faster than 6.5 m/s (measured on the reservoir before the scene fix). Windows by the rule above from
# its unperturbed start and five perturbed starts on the fixed reservoir (TAG=stdterm-fixed bash
# scripts/spheric_ensemble.sh mps-hs-hl 5 coarse --set Scheme/Collision/Enabled=true --set "Scheme/Standard Offset
# In PPE=true": peaks 14.00-24.74 kPa, std 4.28 -> 9.7-29.0 kPa; first impact 0.437-0.448 s, std 0.0039 ->
# 0.425-0.460 s).
mpsflow_case_test(NAME spheric_test2_coarse_standard_offset LABELS verification
  ARGS ${CMAKE_SOURCE_DIR}/input/dambreak/spheric-test2.xml --overlay ${CMAKE_SOURCE_DIR}/input/dambreak/coarse.xml
       --scheme ${schemes}/mps-hs-hl.xml --set Scheme/Collision/Enabled=true "--set" "Scheme/Standard Offset In PPE=true"
       "--set" "Output/Snapshot Interval=0"
  CHECK "scripts/compare_spheric.py out/spheric_test2_coarse_standard_offset out/spheric_test2_coarse_standard_offset --until 1.0 --check-coarse --p1-peak-band 9700 29000 --p1-arrival-window 0.425 0.460")

# The benchmark harness, on a matrix small enough for ctest: it must score the runs against the finest one (the
# reference against itself: 0) and produce its CSV (no wall time asserted).
# The harness on two tolerances of one run; then its figures recomputed from the runs' own files
# (test/scripts/check_benchmark.py): the error against the analytical pressure and against the finest run to
# 1e-9, and the looser run differing from the finest, so that comparing the wrong pair fails.
add_test(NAME benchmark_harness_smoke
  COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/benchmark.py out/benchmark_smoke --cases hydrostatic
          --schemes mps-hs-hl --d0 0.02 --presets cg-jacobi --tolerances 1e-8,1e-3
          --mpsflow $<TARGET_FILE:mpsflow>
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(benchmark_harness_smoke PROPERTIES LABELS unit ENVIRONMENT "${MPSFLOW_TEST_ENV}"
  FIXTURES_SETUP benchmark_smoke PASS_REGULAR_EXPRESSION "wrote .*benchmark.csv")
add_test(NAME benchmark_harness_check
  COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/test/scripts/check_benchmark.py out/benchmark_smoke
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(benchmark_harness_check PROPERTIES LABELS unit FIXTURES_REQUIRED benchmark_smoke
  PASS_REGULAR_EXPRESSION "PASS" FAIL_REGULAR_EXPRESSION "FAIL")

# ---------------------------------------------------------------- MPI: the same simulation on 1, 2 and 3 ranks
# mpsflow_mpi_case_test(NAME name RANKS 1 2 3 ARGS mpsflow-args... CHECK "script args with @RUN@"): for each rank
# count N, name_npN_run runs the case under mpirun (one OpenMP thread per rank) into out/name_npN and
# name_npN_check holds the 1-rank verification threshold on that output; for N > 1, name_npN_same compares it
# with the 1-rank run (scripts/compare_runs.py): the same fluid particle count at every step, and every probe
# within 1e-5 of its scale over the first 50 steps (SAME_ARGS changes both windows). Why 1e-5: each PPE solve stops at a relative residual of
# 1e-8 (CG's tolerance in these cases), the runs on different rank counts stop at different iterates of the
# same matrix (ctest -R pressure_distributed: the same rows to 1e-14), so their pressures may differ by up to
# cond(A) x 1e-8 of |p|; cond(A) of these Poisson matrices is of order (cells across the fluid)^2, 10^2-10^3,
# hence 1e-5. Measured: no difference at all at the probes' 10 printed digits, over the whole tank run and
# over the dam break's first 150 steps.
function(mpsflow_mpi_case_test)
  cmake_parse_arguments(T "" "NAME;CHECK;TIMEOUT" "ARGS;RANKS;SAME_ARGS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 900)
  endif()
  if(NOT T_SAME_ARGS)
    set(T_SAME_ARGS --steps 50)
  endif()
  foreach(np ${T_RANKS})
    set(run ${T_NAME}_np${np})
    add_test(NAME ${run}_run
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} --oversubscribe --bind-to none
                     $<TARGET_FILE:mpsflow> ${T_ARGS} --set Output/Directory=out/${run} --set "Output/Progress Interval=30"
             WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
    set_tests_properties(${run}_run PROPERTIES FIXTURES_SETUP ${run} LABELS "mpi;verification"
                         ENVIRONMENT "${MPSFLOW_MPI_TEST_ENV}" TIMEOUT ${T_TIMEOUT} PROCESSORS ${np})
    string(REPLACE "@RUN@" "out/${run}" check "${T_CHECK}")
    separate_arguments(check_args UNIX_COMMAND "${check}")
    add_test(NAME ${run}_check COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/${check_args}
             WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
    set_tests_properties(${run}_check PROPERTIES FIXTURES_REQUIRED ${run} LABELS "mpi;verification")
    if(NOT np EQUAL 1)
      add_test(NAME ${run}_same COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/compare_runs.py
               out/${T_NAME}_np1 out/${run} --probe-tol 1e-5 ${T_SAME_ARGS} WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
      set_tests_properties(${run}_same PROPERTIES FIXTURES_REQUIRED "${T_NAME}_np1;${run}" LABELS "mpi;verification")
    endif()
  endforeach()
endfunction()

# The excited tank (3D, the lattice-stable CMPS-HS-HL of the 1-rank test excited_tank_3d_cmps_hs_hl_regular,
# 11,448 particles) to t = 0.245 s, and the coarse SPHERIC Test 2 (the case's scheme, as spheric_test2_coarse)
# to t = 1.0 s, each with its 1-rank test's threshold. The dam break's runs part after the impact on the box
# (t ~ 0.42 s, step ~ 208: its first difference, in dt's 7th digit, measured on 2 ranks), as its 1-rank runs on 1
# and 2 threads do (709 and 555 steps to 1.0 s): counts and probes are compared over the first 150 steps (0.3 s).
# The dam break runs the case's own scheme with its kick check (Time/Maximum Fluid Speed = 25 m/s): with MPS-HS-HL
# + collisions (the standard gradient, not offered as stable), the scheme of this test before, one particle was
# kicked to 50-70 m/s at t = 0.78 s on 1 and on 3 ranks, and 4 of 8 round-off variants on 1 rank blew up between
# 0.67 and 0.92 s, one through a wall (doc/validation.md, "The coarse runs without CMPS's term").
mpsflow_mpi_case_test(NAME mpi_excited_tank_3d RANKS 1 2 3
  ARGS ${tank3} --scheme ${schemes}/cmps-hs-hl.xml --overlay ${lattice} "--set" "Time/End Time=0.245"
       "--set" "Output/Snapshot Interval=0"
  CHECK "scripts/check_hydrostatic.py @RUN@ --until 0.245 --max-rms 0.01 --no-plot")
# The tank cases' default (the Wendland gradient weight at re = 2.1 d0, with the viscosity, whose Laplacian reads
# the ghosts' velocities) on 1 and 2 ranks, irregular start, with its 1-rank test's threshold (the target, 6 %).
mpsflow_mpi_case_test(NAME mpi_excited_tank_3d_default RANKS 1 2
  ARGS ${tank3} --set Scene/Perturbation/Enabled=true "--set" "Time/End Time=0.245" "--set" "Output/Snapshot Interval=0"
  CHECK "scripts/check_hydrostatic.py @RUN@ --until 0.245 --max-rms 0.06 --no-plot")
mpsflow_mpi_case_test(NAME mpi_spheric_test2_coarse RANKS 1 2 3
  ARGS ${CMAKE_SOURCE_DIR}/input/dambreak/spheric-test2.xml --overlay ${CMAKE_SOURCE_DIR}/input/dambreak/coarse.xml
       "--set" "Output/Snapshot Interval=0.25"
  SAME_ARGS --steps 150 --count-steps 150
  CHECK "scripts/compare_spheric.py @RUN@ @RUN@ --until 1.0 --check-coarse --p1-peak-band 14700 28200 --p1-arrival-window 0.410 0.449")

# The closed, full 2D tank (still_water_closed_2d) on 1 and 2 ranks: its one cluster spans both, so its highest
# particle and its mean source are found across ranks (PressurePoisson::pin_keys, remove_cluster_means); the
# two runs the same over the first 50 steps.
mpsflow_mpi_case_test(NAME mpi_still_water_closed_2d RANKS 1 2 TIMEOUT 300
  ARGS ${tank2} --set Scene/Gravity/Type=constant "--set" "Scene/Tank/Open Top=false"
       "--set" "Scene/Water/Upper Corner={0.18, 0.18}" "--set" "Time/End Time=2" "--set" "Output/Snapshot Interval=1"
  CHECK "scripts/check_rest.py @RUN@ --closed --until 2 --no-loss --max-rms-speed 0.005 --max-rms 0.02")

# Free Surface Pressure = gradient on 1 and 2 ranks: its value reads the neighbours' last pressure, ghosts'
# included; the release check of release_2d_gradient on each, and the two runs the same over their 40 steps.
mpsflow_mpi_case_test(NAME mpi_release_gradient RANKS 1 2 TIMEOUT 300
  ARGS ${CMAKE_SOURCE_DIR}/input/dambreak/column-2d.xml "--set" "Scheme/Free Surface Pressure=gradient"
       "--set" "Time/Maximum Steps=40" "--set" "Output/Snapshot Interval=0.0005"
  SAME_ARGS --steps 40
  CHECK "scripts/release_acceleration.py @RUN@ --step 6 --min-face-ratio 0.95 --max-face-ratio 1.05 --max-rms 0.025 --max-interior-rms 0.02")

# Verlet lists on 1 and 2 ranks (the 3D excited tank, 50 steps, skin 0.5 d0): every step's lists checked against
# brute force on every rank (Neighbor Search/Verify Lists; between rebuilds the ghosts stay and only their motion
# is refreshed), most steps reuse their candidates, and 2 ranks give 1 rank's probes.
mpsflow_mpi_case_test(NAME mpi_verlet_tank_3d RANKS 1 2
  ARGS ${tank3} --set "Time/End Time=0.05" --set "Output/Snapshot Interval=0" --set "Neighbor Search/Skin=0.5"
       --set "Neighbor Search/Verify Lists=true"
  CHECK "test/scripts/check_lists.py @RUN@ --min-reuse 0.8")
# ... and where particles move between ranks (the coarse dam break, 150 steps to t = 0.3 s, skin 1 d0): rebuilds
# with migration and new ghosts, the same counts and probes on 2 ranks as on 1.
mpsflow_mpi_case_test(NAME mpi_verlet_spheric_coarse RANKS 1 2
  ARGS ${CMAKE_SOURCE_DIR}/input/dambreak/spheric-test2.xml --overlay ${CMAKE_SOURCE_DIR}/input/dambreak/coarse.xml
       --scheme ${schemes}/mps-hs-hl.xml --set Scheme/Collision/Enabled=true "--set" "Output/Snapshot Interval=0.1"
       --set "Time/Maximum Steps=150" --set "Neighbor Search/Skin=1.0"
  SAME_ARGS --steps 150 --count-steps 150
  CHECK "test/scripts/check_lists.py @RUN@ --min-reuse 0.4")
# Each gradient's term in the PPE on 1 and 2 ranks, the coarse dam break for 150 steps (0.3 s, the front already
# disordered): CMPS's (Scheme/CMPS Offset In PPE) with CMPS-HS-HL, the standard gradient's beside the surface
# (Scheme/Standard Offset In PPE) with MPS-HS-HL. G_j of a ghost neighbour (and the Dirichlet roles the standard
# term is kept for) come from the owner, so 2 ranks give 1 rank's counts and probes (check_lists.py
# --min-reuse 0: the run completed).
foreach(variant "mpi_offset_in_ppe_spheric_coarse|cmps-hs-hl|CMPS Offset In PPE"
                "mpi_standard_offset_spheric_coarse|mps-hs-hl|Standard Offset In PPE")
  string(REPLACE "|" ";" v "${variant}")
  list(GET v 0 name)
  list(GET v 1 scheme)
  list(GET v 2 option)
  mpsflow_mpi_case_test(NAME ${name} RANKS 1 2
    ARGS ${CMAKE_SOURCE_DIR}/input/dambreak/spheric-test2.xml --overlay ${CMAKE_SOURCE_DIR}/input/dambreak/coarse.xml
         --scheme ${schemes}/${scheme}.xml --set Scheme/Collision/Enabled=true "--set" "Scheme/${option}=true"
         "--set" "Output/Snapshot Interval=0.1" --set "Time/Maximum Steps=150"
    SAME_ARGS --steps 150 --count-steps 150
    CHECK "test/scripts/check_lists.py @RUN@ --min-reuse 0")
endforeach()
# SIGTERM to one rank stops both at the end of the same step, with the final snapshot and the summary written.
add_test(NAME mpi_signal_stops_every_rank
         COMMAND bash ${CMAKE_SOURCE_DIR}/test/scripts/mpi_signal.sh ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:mpsflow>
                 ${tank2} ${CMAKE_BINARY_DIR}/out/mpi_signal
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(mpi_signal_stops_every_rank PROPERTIES LABELS "unit;mpi" ENVIRONMENT "${MPSFLOW_MPI_TEST_ENV}"
                     TIMEOUT 300 PROCESSORS 2)
# An incomplete factorization preset on 2 ranks sits in Ifpack2's additive Schwarz (block Jacobi over the ranks):
# another preconditioner, hence other iterates, but the same solution to the PPE tolerance (first 50 steps).
mpsflow_mpi_case_test(NAME mpi_excited_tank_3d_riluk RANKS 1 2
  ARGS ${tank3} --scheme ${schemes}/cmps-hs-hl.xml --overlay ${lattice} --solver ${CMAKE_SOURCE_DIR}/input/solvers/cg-riluk-kk.xml
       "--set" "Time/End Time=0.05" "--set" "Output/Snapshot Interval=0"
  CHECK "scripts/check_hydrostatic.py @RUN@ --until 0.05 --max-rms 0.05 --no-plot")

mpsflow_mpi_case_test(NAME mpi_excited_tank_3d_muelu RANKS 1 2
  ARGS ${tank3} --solver ${CMAKE_SOURCE_DIR}/input/solvers/cg-muelu.xml
       "--set" "Time/End Time=0.05" "--set" "Output/Snapshot Interval=0"
  CHECK "scripts/check_hydrostatic.py @RUN@ --until 0.05 --max-rms 0.05 --no-plot")
# The coarse dam break on 2 ranks with a reused hierarchy, through the impact (particles change rank: their rows
# get Jacobi until the next build), the case's own scheme (with the CMPS term in the PPE: cmps-hs-hl.xml with
# collisions alone, on edge at the impact, blew up there at 0.45 s on 1 rank and 1 thread with MueLu): every solve
# converged, most reused (measured 244 of 259 on 1 rank, 241 of 259 on 2), the first 50 steps as on 1 rank to
# 1e-5 of each probe.
mpsflow_mpi_case_test(NAME mpi_muelu_reuse_dam_break RANKS 1 2 TIMEOUT 600
  ARGS ${CMAKE_SOURCE_DIR}/input/dambreak/spheric-test2.xml --overlay ${CMAKE_SOURCE_DIR}/input/dambreak/coarse.xml
       "--set" "Time/End Time=0.5"
       "--set" "Output/Snapshot Interval=0" --solver ${CMAKE_SOURCE_DIR}/input/solvers/cg-muelu.xml
       "--set" "Linear Solver/Solver Parameters/Convergence Tolerance=1e-6" "--set" "Linear Solver/Preconditioner Reuse=20"
  CHECK "test/scripts/check_reuse.py @RUN@ --min-share 0.8")
mpsflow_mpi_case_test(NAME mpi_excited_tank_3d_muelu_reuse RANKS 1 2
  ARGS ${tank3} --solver ${CMAKE_SOURCE_DIR}/input/solvers/cg-muelu.xml "--set" "Linear Solver/Preconditioner Reuse=20"
       "--set" "Time/End Time=0.05" "--set" "Output/Snapshot Interval=0"
  CHECK "scripts/check_hydrostatic.py @RUN@ --until 0.05 --max-rms 0.05 --no-plot")

# Kokkos' own options pass through the driver to Kokkos::initialize (this Kokkos names the thread count
# --kokkos-threads; the ctest environment asks for 2 through OMP_NUM_THREADS, the option for 1).
add_test(NAME app_passes_kokkos_options
         COMMAND mpsflow ${tank2} --kokkos-threads=1 --set "Time/Maximum Steps=2"
                 --set Output/Directory=out/kokkos_options WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(app_passes_kokkos_options PROPERTIES LABELS unit ENVIRONMENT "${MPSFLOW_TEST_ENV}"
                     PASS_REGULAR_EXPRESSION "OpenMP with 1 threads")

# A validator's complaint is one line naming the entry, the value and what is valid (not Teuchos' 15-line
# dump with the build machine's include path), and a --set value of the wrong type says which type.
add_test(NAME input_range_error_one_line COMMAND mpsflow ${tank2} "--set" "Scheme/Free Surface Beta=1.5"
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(input_range_error_one_line PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "^mpsflow: [^\n]*excited-tank-2d.xml[^\n]*\"Scheme/Free Surface Beta\" = 1.5 is out of range; valid: 0.5 to 1[^\n]*\n$"
  FAIL_REGULAR_EXPRESSION "ANONYMOUS|Throw number|\\.hpp")
add_test(NAME input_set_wrong_type COMMAND mpsflow ${tank2} "--set" "Time/End Time=abc" WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(input_set_wrong_type PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "\"End Time\" takes a real number[^\n]*not \"abc\"")

# ---------------------------------------------------------------- checkpoints and restart (doc/reliability.md)
# 50 + restart + 50 steps of the excited tank and 150 + 150 of the coarse dam break (Courant dt, collisions,
# to t = 0.6 s, past the box impact) against the same runs made straight: the same particles, probes and logs, bitwise (the step is
# deterministic for a given thread count: the cell sort keeps index order, reductions are static).
set(restart_eq ${CMAKE_SOURCE_DIR}/test/scripts/restart_equivalence.sh)
add_test(NAME restart_equivalence_tank
         COMMAND bash ${restart_eq} $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/out/restart_tank 100 50 0 1 1
                 ${tank3} --set "Time/End Time=0.245" --set "Output/Snapshot Interval=0.02"
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
add_test(NAME restart_equivalence_dam_break
         COMMAND bash ${restart_eq} $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/out/restart_dam_break 300 150 0 1 1
                 ${CMAKE_SOURCE_DIR}/input/dambreak/spheric-test2.xml --overlay ${CMAKE_SOURCE_DIR}/input/dambreak/coarse.xml
                 --scheme ${schemes}/mps-hs-hl.xml --set Scheme/Collision/Enabled=true
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
# Verlet lists (Neighbor Search/Skin): the same dam break with a skin of 0.5 d0, stopped at a checkpoint and
# restarted, against the straight run: bitwise (a checkpoint ends the candidates' life in both runs).
add_test(NAME restart_equivalence_verlet
         COMMAND bash ${restart_eq} $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/out/restart_verlet 300 150 0 1 1
                 ${CMAKE_SOURCE_DIR}/input/dambreak/spheric-test2.xml --overlay ${CMAKE_SOURCE_DIR}/input/dambreak/coarse.xml
                 --scheme ${schemes}/mps-hs-hl.xml --set Scheme/Collision/Enabled=true --set "Neighbor Search/Skin=0.5"
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(restart_equivalence_verlet PROPERTIES LABELS "unit;restart" ENVIRONMENT "${MPSFLOW_TEST_ENV}"
                     TIMEOUT 600 PASS_REGULAR_EXPRESSION "PASS" FAIL_REGULAR_EXPRESSION "FAIL")
# Free Surface Pressure = gradient reads the last step's pressure (doc/theory.md): the 2D column, 20 + restart + 20
# steps against 40 straight, bitwise (the checkpoint holds p); and on 2 ranks, whose ghosts carry it, the same run
# as on 1 (mpi_release_gradient below).
add_test(NAME restart_equivalence_gradient_surface
         COMMAND bash ${restart_eq} $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/out/restart_gradient_surface 40 20 0 1 1
                 ${CMAKE_SOURCE_DIR}/input/dambreak/column-2d.xml --set "Scheme/Free Surface Pressure=gradient"
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(restart_equivalence_gradient_surface PROPERTIES LABELS "unit;restart" ENVIRONMENT "${MPSFLOW_TEST_ENV}"
                     TIMEOUT 300 PASS_REGULAR_EXPRESSION "PASS" FAIL_REGULAR_EXPRESSION "FAIL")
# Preconditioner Reuse: the restarted run has no kept hierarchy and builds one at its first step, where the straight
# run (no checkpoint there) reuses its own: the same run to the PPE tolerance, not bitwise (measured: p within
# 1.1e-6 Pa of 1.7 kPa; asserted 1e-5 of each field's scale). With a checkpoint at the same step in both runs
# (which drops the kept one) they are bitwise on one thread (measured).
add_test(NAME restart_equivalence_muelu_reuse
         COMMAND bash ${restart_eq} $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/out/restart_muelu_reuse 100 50 1e-5 1 1
                 ${tank3} --set "Time/End Time=0.245" --set "Output/Snapshot Interval=0.02"
                 --solver ${CMAKE_SOURCE_DIR}/input/solvers/cg-muelu.xml --set "Linear Solver/Preconditioner Reuse=20"
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(restart_equivalence_muelu_reuse PROPERTIES LABELS "unit;restart" ENVIRONMENT "${MPSFLOW_TEST_ENV}"
                     TIMEOUT 600 PASS_REGULAR_EXPRESSION "PASS" FAIL_REGULAR_EXPRESSION "FAIL")
# kill -9 after a checkpoint, and inside a checkpoint write (MPSFLOW_TEST_FAULT), then restart from what is on disk.
add_test(NAME restart_after_kill
         COMMAND bash ${CMAKE_SOURCE_DIR}/test/scripts/kill_restart.sh $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/out/restart_kill
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
# A file size limit reached mid-run, the output directory removed, a second SIGINT in a long PPE solve.
add_test(NAME output_faults
         COMMAND bash ${CMAKE_SOURCE_DIR}/test/scripts/output_faults.sh $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/out/output_faults
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(restart_equivalence_tank restart_equivalence_dam_break restart_after_kill output_faults PROPERTIES
                     LABELS "unit;restart" ENVIRONMENT "${MPSFLOW_TEST_ENV}" TIMEOUT 600
                     PASS_REGULAR_EXPRESSION "PASS" FAIL_REGULAR_EXPRESSION "FAIL")
set_tests_properties(restart_equivalence_tank PROPERTIES FIXTURES_SETUP restart_tank)
# A restart may change the end and the output, not the scene: one line naming the entry and what may change.
add_test(NAME restart_refuses_scene_change
         COMMAND mpsflow --restart ${CMAKE_BINARY_DIR}/out/restart_tank/restarted --set "Scene/Particle Spacing=0.02"
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(restart_refuses_scene_change PROPERTIES LABELS "unit;restart" FIXTURES_REQUIRED restart_tank
  ENVIRONMENT "${MPSFLOW_TEST_ENV}"
  PASS_REGULAR_EXPRESSION "checkpoint-0000000100.h5: a restart cannot change the scene or the method: \"Scene/Particle Spacing\" = 0.01 -> 0.02; valid changes: Time/End Time")
# A restart may swap the PPE solver by a solver file (--solver) and change nothing else by an overlay: 10 steps
# from the tank's checkpoint with CG + Chebyshev, then a scheme file refused naming its entry.
add_test(NAME restart_solver_swap
         COMMAND bash ${CMAKE_SOURCE_DIR}/test/scripts/restart_solver_swap.sh $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/out/restart_tank/restarted/checkpoints/checkpoint-0000000100.h5
                 ${CMAKE_BINARY_DIR}/out/restart_solver_swap
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(restart_solver_swap PROPERTIES LABELS "unit;restart" FIXTURES_REQUIRED restart_tank
  ENVIRONMENT "${MPSFLOW_TEST_ENV}" PASS_REGULAR_EXPRESSION "PASS" FAIL_REGULAR_EXPRESSION "FAIL")
# A checkpoint from 2 ranks restarted on 3 and on 1 (the 3D tank, 100 + 145 steps) against 1 rank straight: the
# ranks sum in another order, so the PPE stops at other iterates of the same matrix; allowed 1e-6 of each field's
# scale (measured: pressure 1.6e-13, probe A 8e-15 of theirs).
foreach(np 3 1)
  add_test(NAME mpi_restart_2_to_${np}
           COMMAND bash ${restart_eq} $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/out/mpi_restart_2_to_${np}
                   245 100 1e-6 2 ${np} ${tank3} --set "Time/End Time=0.245"
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(mpi_restart_2_to_${np} PROPERTIES LABELS "mpi;restart" ENVIRONMENT "${MPSFLOW_MPI_TEST_ENV};MPIEXEC=${MPIEXEC_EXECUTABLE}"
                       TIMEOUT 600 PROCESSORS 2 PASS_REGULAR_EXPRESSION "PASS" FAIL_REGULAR_EXPRESSION "FAIL")
endforeach()

# Hostile input: 89 malformed cases and command lines (unknown and misspelt keys, wrong types, NaN / inf /
# negative / zero values, inverted, empty and overlapping boxes, water and probes outside the tank, truncated,
# empty, binary, non-ParameterList, recursive-entity and deeply nested files, missing overlays, --set mistakes,
# unusable output directories): each a non-zero exit without a crash or hang, one line naming the file, the
# entry and what is valid, and no output directory left behind (doc/reliability.md).
add_test(NAME input_hostile_suite
         COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/test/scripts/hostile_input.py $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/out/hostile_input
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(input_hostile_suite PROPERTIES LABELS unit TIMEOUT 900
                     PASS_REGULAR_EXPRESSION "PASS" FAIL_REGULAR_EXPRESSION "FAIL")

# Kokkos profiling regions around every phase of the step (issue 13): a minimal Kokkos Tools library
# (test/support/kokkos_region_counter.cpp) loaded with KOKKOS_PROFILE_LIBRARY records each region's calls;
# test/scripts/check_regions.py requires every phase once per step and balanced pushes and pops, and counts the
# Kokkos allocations in each region: after 5 warm-up steps no phase of the step may allocate (the work arrays are
# kept between steps), nor the checks and the output (probes, snapshots), except the PPE solve, whose Tpetra
# matrix and vectors, CG's work vectors and Ifpack2's set-up are made for each new sparsity pattern (the dam
# break: 14.9 + 2.8 a step, reported). The 2D tank (viscosity on), whose pattern stays, with --none-in-solve: the
# solver keeps its structure and CG's iteration, and the solve allocates nothing either (with Belos's solver
# manager, 6 a step); and the coarse dam break with the case's scheme (CMPS's term, collisions, the cluster search).
add_library(kokkos_region_counter SHARED support/kokkos_region_counter.cpp)
add_test(NAME kokkos_profiling_regions
         COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/test/scripts/check_regions.py $<TARGET_FILE:mpsflow>
                 $<TARGET_FILE:kokkos_region_counter> ${tank2} ${CMAKE_BINARY_DIR}/out/kokkos_regions --none-in-solve
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(kokkos_profiling_regions PROPERTIES LABELS unit ENVIRONMENT "${MPSFLOW_TEST_ENV}"
                     PASS_REGULAR_EXPRESSION "PASS" FAIL_REGULAR_EXPRESSION "FAIL")
# The 3D tank at rest on 2 ranks, each rank's report: the distribution (migrants, ghosts, the cell sort) writes
# into kept buffers (ParticleStore, ParticleStorePair) and the solve keeps its structure, so after 5 steps no
# phase allocates, the solve included (before: 26 a distribution and 36 a step in the solve).
add_test(NAME mpi_kokkos_profiling_regions_still_tank
         COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/test/scripts/check_regions.py $<TARGET_FILE:mpsflow>
                 $<TARGET_FILE:kokkos_region_counter> ${tank3} ${CMAKE_BINARY_DIR}/out/mpi_kokkos_regions --none-in-solve
                 --mpiexec ${MPIEXEC_EXECUTABLE} --ranks 2 --set Scene/Gravity/Type=constant --set "Output/Snapshot Interval=0"
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(mpi_kokkos_profiling_regions_still_tank PROPERTIES LABELS "mpi;unit" ENVIRONMENT "${MPSFLOW_MPI_TEST_ENV}"
                     PROCESSORS 2 PASS_REGULAR_EXPRESSION "PASS" FAIL_REGULAR_EXPRESSION "FAIL")
add_test(NAME kokkos_profiling_regions_dam_break
         COMMAND ${MPSFLOW_PYTHON} ${CMAKE_SOURCE_DIR}/test/scripts/check_regions.py $<TARGET_FILE:mpsflow>
                 $<TARGET_FILE:kokkos_region_counter> ${CMAKE_SOURCE_DIR}/input/dambreak/spheric-test2.xml
                 ${CMAKE_BINARY_DIR}/out/kokkos_regions_dam_break --overlay ${CMAKE_SOURCE_DIR}/input/dambreak/coarse.xml
                 --set "Output/Snapshot Interval=0"
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(kokkos_profiling_regions_dam_break PROPERTIES LABELS unit ENVIRONMENT "${MPSFLOW_TEST_ENV}"
                     PASS_REGULAR_EXPRESSION "PASS" FAIL_REGULAR_EXPRESSION "FAIL")
