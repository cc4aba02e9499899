# Writes the files of DIR matching PATTERN into OUT as a C++ array ARRAY of {name, text} raw
# strings of the struct STRUCT, sorted by name; each name is the file's name, or with STEM=ON its
# name without the extension. Text that is part of the program: the species presets
# (configs/species/*.toml), the Slurm templates (lib/xylo/shard/slurm/*).
file(GLOB files "${DIR}/${PATTERN}")
list(SORT files)
set(body "// Generated from ${DIR}/${PATTERN}; do not edit.\nstruct ${STRUCT} {\n    const char* name;\n    const char* text;\n};\nconstexpr ${STRUCT} ${ARRAY}[] = {\n")
foreach(f IN LISTS files)
  if(STEM)
    get_filename_component(name "${f}" NAME_WE)
  else()
    get_filename_component(name "${f}" NAME)
  endif()
  file(READ "${f}" content)
  string(FIND "${content}" ")xylo\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${f} contains the raw-string delimiter )xylo\"")
  endif()
  string(APPEND body "    {\"${name}\", R\"xylo(${content})xylo\"},\n")
endforeach()
string(APPEND body "};\n")
file(WRITE "${OUT}" "${body}")
