# The PETSc backend's tests (tests/petsc/). In a build with -DSPROUT_PETSC=ON:
# 2-rank runs of fig06b (elastic), fig10d (diffusion and elastic) and the
# refining fig13a_kpar against the serial run; the same on 1 rank; the
# replica check; PETSc options; freed memory returned (malloc_release.lua).
# In a build without it: the refusal, and freed memory returned.
set(PT ${CMAKE_CURRENT_SOURCE_DIR}/petsc)
set(PW ${CMAKE_CURRENT_BINARY_DIR}/petsc)
if(SPROUT_PETSC)
  # final positions within 1e-6 x the extent: each step's solves reach
  # relative residual 1e-8 (option tolerance) on both sides; measured
  # differences 1e-9 .. 3e-8 x extent (docs/scale.md)
  foreach(spec "fig06b_sphere_r2;2" "fig10d_sphere_pole_source;2" "fig13a_kpar;2"
               "fig06b_sphere_r2;1")
    list(GET spec 0 model)
    list(GET spec 1 np)
    add_test(NAME petsc_${model}_np${np}
             COMMAND bash ${PT}/run_compare.sh $<TARGET_FILE:sprout_cli> ${MPIEXEC_EXECUTABLE} ${np}
                     ${PROJECT_SOURCE_DIR}/models/${model}.lua 1e-6 ${PW}/${model}_np${np})
    set_tests_properties(petsc_${model}_np${np} PROPERTIES TIMEOUT 300 LABELS petsc)
  endforeach()
  add_test(NAME petsc_diverge COMMAND bash ${PT}/diverge.sh $<TARGET_FILE:sprout_cli>
           ${MPIEXEC_EXECUTABLE} ${PW}/diverge)
  add_test(NAME petsc_options COMMAND bash ${PT}/options.sh $<TARGET_FILE:sprout_cli>
           ${MPIEXEC_EXECUTABLE} ${PROJECT_SOURCE_DIR}/models/fig06b_sphere_r2.lua ${PW}/options)
  set_tests_properties(petsc_diverge petsc_options PROPERTIES TIMEOUT 300 LABELS petsc)
  set(MALLOC_TEST petsc_malloc_release)
  set(MALLOC_LABELS petsc)
else()
  add_test(NAME no_petsc COMMAND bash ${PT}/no_petsc.sh $<TARGET_FILE:sprout_cli>
           ${PROJECT_SOURCE_DIR}/models/fig06b_sphere_r2.lua)
  set_tests_properties(no_petsc PROPERTIES TIMEOUT 60)
  set(MALLOC_TEST malloc_release)
  set(MALLOC_LABELS "")
endif()
# freed memory leaves the process (malloc's mmap and trimming, which
# Debian's PETSc turns off, back on): glibc's malloc, so not under the
# sanitizers, whose allocator holds freed memory in quarantine
if(NOT SPROUT_SANITIZE)
  add_test(NAME ${MALLOC_TEST} COMMAND $<TARGET_FILE:sprout_cli> script ${PT}/malloc_release.lua)
  set_tests_properties(${MALLOC_TEST} PROPERTIES TIMEOUT 60 LABELS "${MALLOC_LABELS}")
endif()
