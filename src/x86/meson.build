# stages_isa.c compiled once per ISA, each in its own static library with its own flags and
# vector layer; no ISA flag reaches shared code.
# LTO stays off for these objects: GCC's LTO merges per-file target flags. They are always
# optimized (-O3, whatever the build type): below -O2 GCC inserts no VZEROUPPER before returns,
# and every AVX kernel must return with a clean upper state (tests/test_isa.c checks it).
isa_flags = {
  'sse2' : ['-msse2'],
  'avx2' : ['-mavx2', '-mfma'],
  'avx512' : ['-mavx512f', '-mavx512vl', '-mavx512dq', '-mavx2', '-mfma'],
}
isa_libs = []
foreach isa, flags : isa_flags
  isa_libs += static_library('texgen_' + isa, 'stages_isa.c',
    include_directories : [inc, include_directories('..')],
    c_args : flags + ['-fno-lto', '-DTG_VEC_HEADER="vec_@0@.h"'.format(isa)],
    override_options : ['optimization=3'],
    pic : true)
endforeach
