# Pictures drawn with cairo: one canvas written whole as PNG or SVG (the same bytes for the same
# drawing), and the chart of a fit (two panels, 1-2-5 ticks, a legend and notes box).
add_library(xylo_plot STATIC
  canvas.cpp
  chart.cpp)
target_link_libraries(xylo_plot PUBLIC xylo_core PRIVATE PkgConfig::CAIRO)
