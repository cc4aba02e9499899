# The xylo libraries: one static library per folder of lib/xylo/, each linking only folders
# listed before it here (README "Architecture", docs/architecture.md):
#
#   xylo_core     core/     vectors, hashing, errors, progress, files written whole, placements   (no dependency)
#   xylo_config   config/   the typed config, its loading, the table of attributes                core, toml++
#   xylo_model    model/    rings, grain, fibre cells, vessels, rays, knots                       config
#   xylo_shade    shade/    dive angle, eq. 4, Marschner et al. 2005                              core
#   xylo_field    field/    the one WoodField: point, lattice and point-list queries; a pixel's mean  model, shade
#   xylo_vdb      vdb/      .vdb files written whole, hashed, read, described; NanoVDB            core, OpenVDB, TBB, json
#   xylo_bake     bake/     leaves of the field into OpenVDB grids; estimates                     field, vdb
#   xylo_shard    shard/    plans of shards, manifests, Slurm scripts, the merge                  bake, vdb
#   xylo_image    image/    EXR, PNG, GIF, LIC; the plane an image lies in                        core, OpenEXR, libpng, giflib, TBB
#   xylo_slice    slice/    a plane of a config, a .vdb or a plan's shards into images            shard, image, shade
#   xylo_plot     plot/     one cairo canvas written whole (PNG, SVG); the chart of a fit          core, cairo
#   xylo_fit      fit/      grain parameters from profiles and face images, their reports         config, image, plot, Ceres
#   xylo_block    block/    a log fitted to photographs of a block; faces scored; the picture     field, image, Ceres
#   xylo_mesh     mesh/     meshes read, cleaned, checked, repaired; boxes (no wood)              core, CGAL, OpenVDB, tinygltf
#   xylo_texture  texture/  a part's UV atlas and texels from the field; .glb, .obj, maps .exr    mesh, field, image
#   xylo_fe       fe/       a part's tetrahedra (TetGen) with material axes; .vtu, .inp            mesh, field
#   xylo_cut      cut/      parts placed in the log, baked to part grids, listed and drawn        mesh, bake, texture, fe, plot
#
# xylo_mesh (and so xylo_cut) is linked by the command line and its tests only: CGAL's headers
# take ~40 s and 1.4 GB per translation unit, so only mesh/mesh_intake.cpp, mesh_read.cpp and
# obb.cpp include them.
add_subdirectory(xylo/core)
add_subdirectory(xylo/config)
add_subdirectory(xylo/model)
add_subdirectory(xylo/shade)
add_subdirectory(xylo/field)
add_subdirectory(xylo/vdb)
add_subdirectory(xylo/bake)
add_subdirectory(xylo/shard)
add_subdirectory(xylo/image)
add_subdirectory(xylo/slice)
add_subdirectory(xylo/plot)
add_subdirectory(xylo/fit)
add_subdirectory(xylo/block)
add_subdirectory(xylo/mesh)
add_subdirectory(xylo/texture)
add_subdirectory(xylo/fe)
add_subdirectory(xylo/cut)
