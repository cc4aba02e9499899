# Fitting grain parameters with Ceres: profiles (CSV, face images), the solve, reports (charts: plot/).
add_library(xylo_fit STATIC
  profile.cpp
  periodogram.cpp
  stats.cpp
  fit.cpp
  report.cpp
  image_profile.cpp
  face_survey.cpp)
target_link_libraries(xylo_fit PUBLIC xylo_config xylo_image xylo_plot Ceres::ceres PRIVATE TBB::tbb)
