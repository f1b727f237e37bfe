# vine::experiments: the paper's experiments on the simulator (Figs. 12, 14-17, 19, 20, Sec.
# V-A, spin), shared by `vine report` and the tests that check the same numbers, and the
# sweeps of `vine evaluate` (scenario generator, process pool, results).
add_library(vine_experiments
  src/open_loop.cpp
  src/jacobian_consistency.cpp
  src/closed_loop.cpp
  src/model_accuracy.cpp
  src/spin_run.cpp
  src/scenario_generator.cpp
  src/scenario_family.cpp
  src/family_draws.cpp
  src/clutter_draws.cpp
  src/run_metrics.cpp
  src/process_pool.cpp
  src/evaluate.cpp
)
add_library(vine::experiments ALIAS vine_experiments)
target_include_directories(vine_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vine_experiments PUBLIC vine::vine vine::sim vine::system PRIVATE vine::io vine::scenario_yaml vine::visp nlohmann_json::nlohmann_json vine_warnings)
