libtexgen_sources = files(
  'api.c',
  'cpu.c',
  'mat.c',
  'plan.c',
  'ref.c',
)

libtexgen = both_libraries('texgen', libtexgen_sources,
  include_directories : inc,
  dependencies : m_dep,
  version : meson.project_version(),
  install : true)
libtexgen_static = libtexgen.get_static_lib()

texgen_exe = executable('texgen',
  files('tool/texgen.c', 'tool/eval.c', 'tool/demo.c', 'tool/args.c'),
  include_directories : [inc, include_directories('.')],
  link_with : libtexgen_static,
  dependencies : m_dep,
  install : true)
