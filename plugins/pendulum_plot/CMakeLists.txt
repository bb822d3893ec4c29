# pendulum_plot: the pendulum graph's figure and error report, drawn with the
# shared SVG writer (libs/svg_plot).
driftflow_add_core(pendulum_plot_core SOURCES pendulum_figure.cpp LIBS svg_plot)
driftflow_add_plugin(pendulum_plot SOURCES plugin.cpp
  LIBS pendulum_plot_core nlohmann_json::nlohmann_json)
