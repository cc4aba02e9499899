# A log fitted to photographs of a block (Ceres): the faces read, the pith axis and ring widths
# fitted, the colours by ring phase, each face scored; the picture of the fit.
add_library(xylo_block STATIC
  block_faces.cpp
  block_fit.cpp
  block_score.cpp
  block_colour.cpp
  block_layers.cpp
  ring_detect.cpp)
target_link_libraries(xylo_block PUBLIC xylo_field xylo_image Ceres::ceres PRIVATE TBB::tbb)
