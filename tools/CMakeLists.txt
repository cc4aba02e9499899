# The xylo command line: main and one small file per subcommand.
add_executable(xylo xylo.cpp cmd_bake.cpp cmd_info.cpp cmd_slice.cpp cmd_fit.cpp cmd_cut.cpp cmd_convert.cpp cmd_sample.cpp cmd_species.cpp cmd_knots.cpp cmd_verify.cpp cmd_plan.cpp cmd_merge.cpp bake_args.cpp args.cpp help.cpp interrupt.cpp progress_bar.cpp)
target_link_libraries(xylo PRIVATE xylo_bake xylo_shard xylo_vdb xylo_slice xylo_image xylo_fit xylo_block xylo_cut CLI11::CLI11
                                   ${XYLO_JEMALLOC})
