# libtgscene: what the `texgen plan` and `texgen run` commands are made of: meshes (built-in and
# Wavefront OBJ through tinyobjloader), scene files (libconfig), the planner and runner, and a
# small software rasterizer writing PNG through libpng. Not part of the installed library.
fs = import('fs')
libconfig_dep = dependency('libconfig')
tinyobj_dep = dependency('tinyobjloader')
png_dep = dependency('libpng')

scene_sources = []
foreach f : ['mesh.c', 'teapot.c', 'obj.cc', 'raster.c', 'image.c', 'outfile.c', 'envmap.c',
             'scenefile.c', 'planner.c', 'runner.c', 'pictures.c']
  if fs.exists(f)
    scene_sources += files(f)
  endif
endforeach

libtgscene = static_library('tgscene', scene_sources,
  include_directories : [inc, include_directories('..')],
  dependencies : [libconfig_dep, tinyobj_dep, png_dep, m_dep],
  link_with : libtexgen_static)
tgscene_dep = declare_dependency(link_with : [libtgscene, libtexgen_static],
  include_directories : [inc, include_directories('.')],
  dependencies : [libconfig_dep, tinyobj_dep, png_dep, m_dep])
