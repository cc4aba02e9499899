# Image files (EXR, PNG, GIF), line integral convolution, separable filters, and the plane an image
# of the log lies in.
add_library(xylo_image STATIC
  exr.cpp
  png.cpp
  gif.cpp
  lic.cpp
  plane.cpp
  filter.cpp)
target_link_libraries(xylo_image PUBLIC xylo_core
                      PRIVATE OpenEXR::OpenEXR OpenEXR::OpenEXRCore Imath::Imath PNG::PNG GIF::GIF TBB::tbb)
