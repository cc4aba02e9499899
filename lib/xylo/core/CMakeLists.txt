# Vectors, hashing, errors and the names of options in them, progress reports and files written
# whole; the bottom of the tree.
add_library(xylo_core STATIC
  atomic_file.cpp option_name.cpp)
target_include_directories(xylo_core PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_compile_definitions(xylo_core PUBLIC XYLO_VERSION="${PROJECT_VERSION}")
