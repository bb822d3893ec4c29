driftflow_add_core(mems_sim_source_core SOURCES mems_sim.cpp sim_avar.cpp)
# No fused multiply-add: the noise must be bit-identical on every machine.
target_compile_options(mems_sim_source_core PUBLIC -ffp-contract=off)
driftflow_add_plugin(mems_sim_source SOURCES plugin.cpp LIBS mems_sim_source_core)
