# The closed loop: scenario + simulator + controller, per-tick samples, summary.json, log, plots.
add_library(poise_experiment metrics.cpp plots.cpp pushmap.cpp)
target_include_directories(poise_experiment PUBLIC ${CMAKE_SOURCE_DIR}/include)
# plots.cpp finds tools/plot_run.py and plot_pushmap.py through robot::data_dir().
# metrics.hpp names walk::Foot (the foot of a footstep).
target_link_libraries(poise_experiment PUBLIC poise_scenario poise_walk nlohmann_json::nlohmann_json
                                       PRIVATE poise_warnings poise_robot)
# The closed-loop runner needs the simulator and the controller; until they link, the
# metrics build alone (the runner and the closed-loop tests are skipped).
if(TARGET poise_sim AND TARGET poise_wbc AND TARGET poise_hls_io)
  target_sources(poise_experiment PRIVATE closed_loop.cpp runner.cpp soak.cpp)
  target_link_libraries(poise_experiment PUBLIC poise_wbc poise_sim poise_robot PRIVATE poise_hls_io)
endif()
