libtexgen_sources = files(
  'api.c',
  'cpu.c',
  'mat.c',
  'plan.c',
  'program.c',
  'ref.c',
  'vertex_format.c',
)

isa_objects = []
if host_machine.cpu_family() in ['x86', 'x86_64']
  subdir('x86')
  foreach l : isa_libs
    isa_objects += l.extract_all_objects(recursive : false)
  endforeach
endif

# The precise tier's scalar kernel: plain scalar code (no auto-vectorization), whatever the
# build type.
precise_scalar_lib = static_library('texgen_precise_scalar', 'precise_scalar.c',
  include_directories : [inc, include_directories('.')],
  c_args : meson.get_compiler('c').get_supported_arguments('-fno-tree-vectorize'),
  pic : true)
isa_objects += precise_scalar_lib.extract_all_objects(recursive : false)

# (on Windows the DLL exports TG_API symbols: TG_BUILDING_DLL; texgen.h)
libtexgen = both_libraries('texgen', libtexgen_sources,
  objects : isa_objects,
  include_directories : inc,
  c_args : host_machine.system() in ['windows', 'cygwin'] ? ['-DTG_BUILDING_DLL'] : [],
  dependencies : m_dep,
  version : meson.project_version(),
  install : true)
libtexgen_static = libtexgen.get_static_lib()

subdir('scene')

# Where the installed tool finds its data (the bundled scenes, installed by the top-level
# meson.build into DATADIR/texgen): relative to its executable (BINDIR/../DATADIR/texgen when
# both options are relative to the prefix, as by default), else as configured. No path of the
# source tree is compiled in: an uninstalled build finds the source tree through
# texgen-uninstalled, written here beside the executable and never installed (src/tool/datadir.c).
tg_bindir = get_option('bindir')
tg_datadir = get_option('datadir')
tg_datadir_rel = ''
if not tg_bindir.startswith('/') and not tg_datadir.startswith('/')
  tg_up = ''
  foreach part : tg_bindir.split('/')
    if part != '' and part != '.'
      tg_up = tg_up == '' ? '..' : tg_up / '..'
    endif
  endforeach
  tg_datadir_rel = (tg_up == '' ? '.' : tg_up) / tg_datadir / 'texgen'
endif
tg_datadir_abs = get_option('prefix') / tg_datadir / 'texgen'
configure_file(input : 'tool/texgen-uninstalled.in', output : 'texgen-uninstalled',
  configuration : {'SOURCE_ROOT' : meson.project_source_root()})

texgen_exe = executable('texgen',
  files('tool/texgen.c', 'tool/eval.c', 'tool/evalparse.c', 'tool/demo.c', 'tool/args.c',
        'tool/scene_cmd.c', 'tool/json.c', 'tool/datadir.c'),
  c_args : ['-DTG_DATADIR_REL="' + tg_datadir_rel + '"',
            '-DTG_DATADIR_ABS="' + tg_datadir_abs + '"'],
  include_directories : [inc, include_directories('.'), include_directories('scene')],
  dependencies : [tgscene_dep, m_dep],
  install : true)
