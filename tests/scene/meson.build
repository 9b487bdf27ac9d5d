# Tests of the scene layer (meshes, rasterizer and images, scene files, planner and runner).
fs = import('fs')
foreach name : ['mesh', 'raster', 'scenefile', 'planner', 'outfile']
  src = 'test_' + name + '.c'
  if fs.exists(src)
    exe = executable('test_' + name, src, '../testutil.c',
      include_directories : [inc, include_directories('../../src'), include_directories('..')],
      dependencies : [tgscene_dep, cmocka_dep, m_dep],
      c_args : ['-DTG_SOURCE_ROOT="' + meson.project_source_root() + '"'])
    test(name, exe, timeout : 300, suite : 'scene')
  endif
endforeach
# The pictures (pictures.c): the atlas layout and the diff panels' heat scale.
test_pictures_exe = executable('test_pictures', 'test_pictures.c',
  include_directories : [inc, include_directories('../../src'), include_directories('..')],
  dependencies : [tgscene_dep, cmocka_dep, m_dep],
  c_args : ['-DTG_SOURCE_ROOT="' + meson.project_source_root() + '"'])
test('pictures', test_pictures_exe, timeout : 300, suite : 'scene')
