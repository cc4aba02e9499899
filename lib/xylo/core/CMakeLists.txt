# Vectors, hashing, errors, the progress bar and files written whole; the bottom of the tree.
add_library(xylo_core STATIC
  atomic_file.cpp
  progress.cpp)
target_include_directories(xylo_core PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_compile_definitions(xylo_core PUBLIC XYLO_VERSION="${PROJECT_VERSION}")
