# Drop-in examples (README "Drop-in use"): each is one C file written as a wrapper author would
# write it, against the public header and the library only (no src/ or tests/ includes), and a
# test (suite 'examples') whose main() checks its results against formulas written out in the
# file. tests/test_install.sh compiles and runs the same files against an installed copy
# (-I PREFIX/include -L PREFIX/lib -ltexgen).
example_programs = ['processvertices', 'gl_units']

foreach name : example_programs
  exe = executable('example_' + name, name + '.c',
    include_directories : inc,
    link_with : libtexgen_static,
    dependencies : m_dep)
  test(name, exe, suite : 'examples')
endforeach
