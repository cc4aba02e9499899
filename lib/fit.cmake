# Fitting grain parameters to profiles with Ceres.
add_library(xylo_fit STATIC
  xylo/fit/profile.cpp
  xylo/fit/periodogram.cpp
  xylo/fit/fit.cpp)
target_include_directories(xylo_fit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(xylo_fit PUBLIC xylo_model Ceres::ceres)
