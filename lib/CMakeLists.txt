# The xylo libraries: one static library per folder of lib/xylo/, each linking only folders
# listed before it here (README "Architecture"):
#
#   xylo_core    core/    vectors, hashing, errors, progress, files written whole   (no dependency)
#   xylo_config  config/  the typed config, its loading, the table of attributes    core, toml++
#   xylo_model   model/   rings, grain, fibre cells, vessels, rays                  config
#   xylo_field   field/   the one WoodField: point, lattice and point-list queries  model
#   xylo_bake    bake/    leaves of the field into OpenVDB grids, .vdb files        field, OpenVDB, TBB, json
#   xylo_image   image/   EXR, PNG, GIF, LIC; the plane an image lies in            core, OpenEXR, libpng, giflib, TBB
#   xylo_shade   shade/   dive angle, eq. 4, Marschner et al. 2005                  core
#   xylo_slice   slice/   a plane of a config or a .vdb into images                 bake, image, shade
#   xylo_fit     fit/     grain parameters from profiles and face images, plots     config, image, Ceres, cairo
#   xylo_cut     cut/     part meshes in, placed in the log, baked to part grids    bake, image, CGAL, tinygltf
#
# xylo_cut is linked by the command line and its tests only: CGAL's headers take ~40 s and
# 1.4 GB per translation unit (CGAL 5.5's Polygon_mesh_processing), so only its mesh_intake.cpp,
# mesh_read.cpp and obb.cpp include them.
add_subdirectory(xylo/core)
add_subdirectory(xylo/config)
add_subdirectory(xylo/model)
add_subdirectory(xylo/field)
add_subdirectory(xylo/bake)
add_subdirectory(xylo/image)
add_subdirectory(xylo/shade)
add_subdirectory(xylo/slice)
add_subdirectory(xylo/fit)
add_subdirectory(xylo/cut)
