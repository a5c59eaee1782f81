# Benchmarks are `lucent bench ...` subcommands (tools/lucent/cmd_bench*.cpp); this folder holds
# the scripts that run them and turn their JSON into tables and plots.
add_executable(compare_profiles compare_profiles.cpp)
target_link_libraries(compare_profiles PRIVATE lucent)
target_compile_options(compare_profiles PRIVATE ${LUCENT_WARNINGS})
# The solver against the exact Robin solution and Jensen's dipole (library internals: src/acquire).
add_executable(dipole_profiles dipole_profiles.cpp)
target_link_libraries(dipole_profiles PRIVATE lucent_internal)
target_compile_options(dipole_profiles PRIVATE ${LUCENT_WARNINGS})
# How far each point's profile is from its radial average (docs/results.md, "Anisotropy").
add_executable(anisotropy anisotropy.cpp)
target_link_libraries(anisotropy PRIVATE lucent)
target_compile_options(anisotropy PRIVATE ${LUCENT_WARNINGS})
# Where a measured rendering is brighter than a model's, per vertex (docs/rendering.md, Fig. 1).
add_executable(render_specks render_specks.cpp)
target_link_libraries(render_specks PRIVATE lucent_internal)
target_compile_options(render_specks PRIVATE ${LUCENT_WARNINGS})
# The ceiling of the NMF kernel's loop shapes on an AVX-512 core (docs/fitting.md, round 5).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_executable(nmf_loop_ceiling nmf_loop_ceiling.cpp)
  target_compile_options(nmf_loop_ceiling PRIVATE ${LUCENT_WARNINGS} -O3)
endif()
