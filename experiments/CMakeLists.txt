find_package(Threads REQUIRED)
find_package(SQLite3 REQUIRED)
# Sweeps and the results database. Schemes come from swarm::SchemeRegistry, so this
# module does not depend on baselines: whatever a tool registered runs in a sweep.
vmcs_add_module(experiments
  SOURCES src/sweep.cpp src/results_db.cpp src/sqlite.cpp
  PUBLIC_DEPS vmcs::swarm
  PRIVATE_DEPS yaml-cpp Threads::Threads SQLite::SQLite3)
