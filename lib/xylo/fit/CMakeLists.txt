# Fitting grain parameters with Ceres: profiles (CSV, face images), the solve, reports and plots.
add_library(xylo_fit STATIC
  profile.cpp
  periodogram.cpp
  stats.cpp
  fit.cpp
  report.cpp
  plot.cpp
  image_profile.cpp)
target_link_libraries(xylo_fit PUBLIC xylo_config xylo_image Ceres::ceres PRIVATE PkgConfig::CAIRO TBB::tbb)
