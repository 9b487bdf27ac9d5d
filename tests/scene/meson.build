# Tests of the scene layer (meshes, rasterizer and images, scene files, planner and runner).
fs = import('fs')
foreach name : ['mesh', 'raster', 'scenefile', 'planner']
  src = 'test_' + name + '.c'
  if fs.exists(src)
    exe = executable('test_' + name, src, '../testutil.c',
      include_directories : [inc, include_directories('../../src'), include_directories('..')],
      dependencies : [tgscene_dep, cmocka_dep, m_dep],
      c_args : ['-DTG_SOURCE_ROOT="' + meson.project_source_root() + '"'])
    test(name, exe, timeout : 300, suite : 'scene')
  endif
endforeach
