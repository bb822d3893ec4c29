driftflow_add_test(test_svg_plot SOURCES svg_plot_test.cpp LIBS svg_plot)
