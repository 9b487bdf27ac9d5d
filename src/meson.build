libtexgen_sources = files(
  'api.c',
  'cpu.c',
  'mat.c',
  'plan.c',
  'ref.c',
)

isa_objects = []
if host_machine.cpu_family() in ['x86', 'x86_64']
  subdir('x86')
  foreach l : isa_libs
    isa_objects += l.extract_all_objects(recursive : false)
  endforeach
endif

libtexgen = both_libraries('texgen', libtexgen_sources,
  objects : isa_objects,
  include_directories : inc,
  dependencies : m_dep,
  version : meson.project_version(),
  install : true)
libtexgen_static = libtexgen.get_static_lib()

subdir('scene')

texgen_exe = executable('texgen',
  files('tool/texgen.c', 'tool/eval.c', 'tool/evalparse.c', 'tool/demo.c', 'tool/args.c', 'tool/scene_cmd.c'),
  c_args : ['-DTG_DEFAULT_SCENE="' + meson.project_source_root() / 'scenes' / 'teapot.scene' + '"'],
  include_directories : [inc, include_directories('.'), include_directories('scene')],
  dependencies : [tgscene_dep, m_dep],
  install : true)
