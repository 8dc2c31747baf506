# libFuzzer targets: every fuzz_<name>.cpp here becomes kiip_fuzz_<name>, built only when
# KIIP_FUZZ is ON and the compiler is clang (-fsanitize=fuzzer,address,undefined).
# Seed corpora are copied into the build tree (never into the repository) from
# KIIP_DATA_DIR when it exists: corpus/<name>/ next to each binary. See docs/formats.md.
option(KIIP_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(NOT KIIP_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "KIIP_FUZZ needs clang (libFuzzer); fuzz targets are not built with ${CMAKE_CXX_COMPILER_ID}")
  return()
endif()

# Small seed files per fuzzer, relative to KIIP_DATA_DIR. Other fuzzers add their own
# list as KIIP_FUZZ_SEEDS_<name>; a fuzzer without one starts from an empty corpus.
set(KIIP_FUZZ_SEEDS_c3d
  btkdata/others/MyCube.c3d
  ezc3d-testFiles/FP_Type3.c3d
  ezc3d-testFiles/Optotrak.c3d
  c3d-org/sample_02/pc_int.c3d
  c3d-org/sample_02/dec_int.c3d
  c3d-org/sample_02/sgi_int.c3d
  c3d-org/sample_16/golf.c3d)
set(KIIP_FUZZ_SEEDS_bvh
  bvh/pymo/AV_8Walk_Meredith_HVHA_Rep1.bvh
  bvh/bvh11/131_01.bvh)
set(KIIP_FUZZ_SEEDS_trc
  btkdata/TRCSamples/MOTEK/T.trc
  biobuddy/static.trc)

file(GLOB fuzz_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp")
foreach(source IN LISTS fuzz_sources)
  get_filename_component(stem "${source}" NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" name "${stem}")
  set(target "kiip_fuzz_${name}")
  add_executable(${target} "${source}")
  target_link_libraries(${target} PRIVATE kiip::kiip)
  if(TARGET kiip_project_options)
    target_link_libraries(${target} PRIVATE kiip_project_options)  # the project's warning flags
  endif()
  target_compile_options(${target} PRIVATE -g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined
    -fno-sanitize-recover=undefined)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  set(corpus "${CMAKE_CURRENT_BINARY_DIR}/corpus/${name}")
  file(MAKE_DIRECTORY "${corpus}")
  if(IS_DIRECTORY "${KIIP_DATA_DIR}" AND DEFINED KIIP_FUZZ_SEEDS_${name})
    foreach(seed IN LISTS KIIP_FUZZ_SEEDS_${name})
      if(EXISTS "${KIIP_DATA_DIR}/${seed}")
        file(COPY "${KIIP_DATA_DIR}/${seed}" DESTINATION "${corpus}"
          FILE_PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
      endif()
    endforeach()
  endif()
endforeach()
