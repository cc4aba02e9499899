# The xylo libraries: xylo_model (the wood model, light: toml++ only) and xylo_vdb (baking
# and reading OpenVDB files).

# The embedded default config: configs/default.toml as a C++ raw string.
set(XYLO_DEFAULT_CONFIG ${PROJECT_SOURCE_DIR}/configs/default.toml)
set(XYLO_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${XYLO_GENERATED}/default_config.inc
  COMMAND ${CMAKE_COMMAND} -DIN=${XYLO_DEFAULT_CONFIG} -DOUT=${XYLO_GENERATED}/default_config.inc
          -P ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${XYLO_DEFAULT_CONFIG} ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  COMMENT "Embedding configs/default.toml")

add_library(xylo_model STATIC
  xylo/config/config.cpp
  xylo/config/load.cpp
  xylo/config/toml_reader.cpp
  xylo/model/rings.cpp
  xylo/model/grain.cpp
  xylo/model/fiber_cells.cpp
  xylo/model/random.cpp
  xylo/model/vessels.cpp
  xylo/model/rays.cpp
  xylo/field/wood_field.cpp
  xylo/core/atomic_file.cpp
  ${XYLO_GENERATED}/default_config.inc)
target_include_directories(xylo_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${XYLO_GENERATED})
target_link_libraries(xylo_model PUBLIC tomlplusplus::tomlplusplus)
target_compile_definitions(xylo_model PUBLIC XYLO_VERSION="${PROJECT_VERSION}")

add_library(xylo_vdb STATIC
  xylo/bake/bake.cpp
  xylo/bake/estimate.cpp
  xylo/bake/vdb_io.cpp
  xylo/bake/info.cpp
  xylo/core/progress.cpp)
target_include_directories(xylo_vdb PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(xylo_vdb PUBLIC xylo_model OpenVDB::openvdb TBB::tbb nlohmann_json::nlohmann_json)
include(slice.cmake)

# xylo_image: EXR, PNG and GIF files of slices, and line integral convolution pictures.
add_library(xylo_image STATIC
  xylo/image/exr.cpp
  xylo/image/png.cpp
  xylo/image/gif.cpp
  xylo/image/lic.cpp)
target_include_directories(xylo_image PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(xylo_image PUBLIC xylo_model
                      PRIVATE OpenEXR::OpenEXR Imath::Imath PNG::PNG GIF::GIF TBB::tbb)

# Shading models for slices (light: the model library only).
add_library(xylo_shade STATIC
  xylo/shade/marschner.cpp)
target_include_directories(xylo_shade PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(xylo_shade PUBLIC xylo_model)

# Fit plots: points, fitted curve and residuals drawn with cairo to PNG or SVG.
add_library(xylo_plot STATIC
  xylo/fit/plot.cpp)
target_include_directories(xylo_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(xylo_plot PUBLIC xylo_model PRIVATE PkgConfig::CAIRO)
include(fit.cmake)

# Face images to grain profiles for fitting (structure tensor, dive angle).
add_library(xylo_faceprofile STATIC
  xylo/fit/image_profile.cpp)
target_include_directories(xylo_faceprofile PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(xylo_faceprofile PUBLIC xylo_image xylo_slice PRIVATE TBB::tbb)
