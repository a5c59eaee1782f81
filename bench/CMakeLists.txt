# Benchmarks are `lucent bench ...` subcommands (tools/lucent/cmd_bench*.cpp); this folder holds
# the scripts that run them and turn their JSON into tables and plots.
