# Scale-out: a bake split into leaf-aligned shards (the plan and its manifest), the Slurm job
# array that bakes them (its scripts templates of their own, slurm/, embedded at build time by cmake/embed_folder.cmake), and
# the merge of the shards into the single bake's file.
set(XYLO_SHARD_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(GLOB XYLO_SLURM_TEMPLATES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/slurm/*)
add_custom_command(
  OUTPUT ${XYLO_SHARD_GENERATED}/slurm_templates.inc
  COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/slurm -DPATTERN=* -DSTRUCT=EmbeddedTemplate
          -DARRAY=kEmbeddedTemplates -DSTEM=OFF -DOUT=${XYLO_SHARD_GENERATED}/slurm_templates.inc
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_folder.cmake
  DEPENDS ${XYLO_SLURM_TEMPLATES} ${PROJECT_SOURCE_DIR}/cmake/embed_folder.cmake
  COMMENT "Embedding lib/xylo/shard/slurm/*")
add_library(xylo_shard STATIC
  plan.cpp
  manifest.cpp
  merge.cpp
  slurm.cpp
  ${XYLO_SHARD_GENERATED}/slurm_templates.inc)
target_include_directories(xylo_shard PRIVATE ${XYLO_SHARD_GENERATED})
target_link_libraries(xylo_shard PUBLIC xylo_bake xylo_vdb nlohmann_json::nlohmann_json PRIVATE PkgConfig::XXHASH)
