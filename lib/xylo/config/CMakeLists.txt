# The typed config of one log: the TOML schema, loading, validation, the resolved config as
# TOML, and the embedded default (configs/default.toml as a C++ raw string).
set(XYLO_DEFAULT_CONFIG ${PROJECT_SOURCE_DIR}/configs/default.toml)
set(XYLO_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${XYLO_GENERATED}/default_config.inc
  COMMAND ${CMAKE_COMMAND} -DIN=${XYLO_DEFAULT_CONFIG} -DOUT=${XYLO_GENERATED}/default_config.inc
          -P ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${XYLO_DEFAULT_CONFIG} ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  COMMENT "Embedding configs/default.toml")

file(GLOB XYLO_SPECIES_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/configs/species/*.toml)
add_custom_command(
  OUTPUT ${XYLO_GENERATED}/species.inc
  COMMAND ${CMAKE_COMMAND} -DDIR=${PROJECT_SOURCE_DIR}/configs/species -DPATTERN=*.toml -DSTRUCT=EmbeddedSpecies
          -DARRAY=kEmbeddedSpecies -DSTEM=ON -DOUT=${XYLO_GENERATED}/species.inc
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_folder.cmake
  DEPENDS ${XYLO_SPECIES_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_folder.cmake
  COMMENT "Embedding configs/species/*.toml")

add_library(xylo_config STATIC
  attributes.cpp
  config.cpp
  load.cpp
  ring_series.cpp
  schema.cpp
  toml_reader.cpp
  ${XYLO_GENERATED}/default_config.inc
  ${XYLO_GENERATED}/species.inc)
target_include_directories(xylo_config PRIVATE ${XYLO_GENERATED})
target_link_libraries(xylo_config PUBLIC xylo_core tomlplusplus::tomlplusplus)
