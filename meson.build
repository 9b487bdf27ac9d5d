project('texgen', 'c', 'cpp',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>= 1.0.0',
  default_options : [
    'c_std=c11',
    'warning_level=2',
    'buildtype=release',
    'b_ndebug=if-release',
    'default_library=both',
  ])

cc = meson.get_compiler('c')

# Floating point is a policy: no contraction into FMA behind our back, no fast-math.
project_c_args = cc.get_supported_arguments([
  '-ffp-contract=off',
  '-fno-fast-math',
  '-fvisibility=hidden',
  '-Wshadow',
  '-Wstrict-prototypes',
  '-Wmissing-prototypes',
  '-Wdouble-promotion',
])
add_project_arguments(project_c_args, language : 'c')
add_project_arguments(meson.get_compiler('cpp').get_supported_arguments(
  ['-ffp-contract=off', '-fno-fast-math', '-fvisibility=hidden']), language : 'cpp')
add_project_arguments('-D_POSIX_C_SOURCE=200809L', language : 'c')

# Fuzzing build (fuzz/, -Dfuzz=true, clang only): coverage feedback from every library too, and
# sanitizer reports that abort so that libFuzzer counts them as crashes.
fuzz_enabled = get_option('fuzz') and cc.get_id() == 'clang'
if fuzz_enabled
  add_project_arguments('-fsanitize=fuzzer-no-link', '-fno-sanitize-recover=all',
    language : ['c', 'cpp'])
endif

m_dep = cc.find_library('m', required : false)

inc = include_directories('include')
subdir('include')

subdir('src')

# The installed tool stands alone: the bundled scenes (and every file beside them that a scene
# includes or reads) in DATADIR/texgen/scenes, where `texgen run` finds its default scene
# (src/tool/datadir.c); the documentation in DATADIR/doc/texgen; the man page texgen(1).
install_subdir('scenes', install_dir : get_option('datadir') / 'texgen')
install_data('README.md', 'docs/scene-format.md', 'docs/json.md',
  install_dir : get_option('datadir') / 'doc' / 'texgen')
install_man('docs/texgen.1')

pkg = import('pkgconfig')
pkg.generate(libtexgen,
  name : 'texgen',
  description : 'Fixed-function texture-coordinate generation (sphere maps, reflection, texture matrix) on the CPU',
  libraries_private : ['-lm'])

texgen_dep = declare_dependency(link_with : libtexgen_static, include_directories : inc,
  dependencies : m_dep)

if get_option('tests')
  subdir('tests')
  subdir('examples')
endif

subdir('bench')

# libFuzzer targets (only with -Dfuzz=true and clang) and the replay of their corpora and
# regression inputs (part of the normal test suite)
subdir('fuzz')
