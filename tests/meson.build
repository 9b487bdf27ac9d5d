# cmocka test suite. Every test program links the static library (so internal symbols are
# reachable where a test needs them) and the oracle: double precision (oracle.c) and the same
# code in long double (oracle_ld.c, oracle_eval_ld).
cmocka_dep = dependency('cmocka')

oracle_lib = static_library('oracle', 'oracle.c', 'oracle_ld.c',
  include_directories : inc,
  dependencies : m_dep)

unit_tests = {
  'modes' : 'test_modes.c',
  'policies' : 'test_policies.c',
  'article' : 'test_article.c',
  'hardcases' : 'test_hardcases.c',
  'api' : 'test_api.c',
  'streams' : 'test_streams.c',
  'isa' : 'test_isa.c',
  'threads' : 'test_threads.c',
  'edges' : 'test_edges.c',
  'stack' : 'test_stack.c',
  'fidelity' : 'test_fidelity.c',
  'precise' : 'test_precise.c',
  'vertex_format' : 'test_vertex_format.c',
  'indexed' : 'test_indexed.c',
  'stages' : 'test_stages.c',
  'programs' : 'test_programs.c',
}

# Per-test timeouts (seconds) where 120 is not enough: test_isa runs every mode x tier x ISA x
# count and must also pass under qemu (with meson's --timeout-multiplier).
unit_timeouts = {
  'isa' : 600,
  'stack' : 300,
  'programs' : 300, # about 20 s natively; 4.5 min under qemu -cpu Nehalem, 7.5 under Haswell
}

# Extra dependencies of single tests: test_threads and test_stack run pthreads.
unit_deps = {
  'threads' : [dependency('threads')],
  'stack' : [dependency('threads')],
}

# Extra sources of single tests: test_fidelity's second comparator, Mesa's float order.
unit_srcs = {
  'fidelity' : ['mesa_order.c'],
}

foreach name, src : unit_tests
  exe = executable('test_' + name, src, 'testutil.c', unit_srcs.get(name, []),
    include_directories : [inc, include_directories('../src')],
    link_with : [libtexgen_static, oracle_lib],
    dependencies : [cmocka_dep, m_dep] + unit_deps.get(name, []))
  test(name, exe, timeout : unit_timeouts.get(name, 120), suite : 'unit')
endforeach

nm = find_program('nm', required : false)
if nm.found()
  test('symbols', find_program('check_symbols.sh'),
    args : [libtexgen.get_shared_lib(), libtexgen_static, nm.full_path()])
endif

test('cli', find_program('test_cli.sh'), args : [texgen_exe], timeout : 120)

# The installed tool stands alone: meson install into a temporary DESTDIR, moved elsewhere, the
# source and build trees hidden; the installed texgen finds its scenes and its man page renders.
meson_prog = find_program('meson', required : false)
if meson_prog.found()
  test('install', find_program('test_install.sh'),
    args : [meson_prog.full_path(), meson.project_build_root(), meson.project_source_root()],
    timeout : 300)
endif

subdir('scene')
