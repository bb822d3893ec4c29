# svg_plot: the dependency-free SVG line-plot writer that allan_sink (allan.svg)
# and pendulum_plot (pendulum.svg) both draw with. A library of its own so
# neither plugin depends on the other.
driftflow_add_core(svg_plot SOURCES svg_plot.cpp)
