# Measurements. tier_errors: each tier's error on each ISA against the tests' double oracle
# (so it needs the test helpers, built only with -Dtests=true).
if get_option('tests')
  tier_errors = executable('tier_errors',
    'tier_errors.c', '../tests/testutil.c',
    include_directories : [inc, include_directories('../tests')],
    link_with : [libtexgen_static, oracle_lib],
    dependencies : m_dep)
endif

# The benchmark harness (bench/README.md): cases described in C, registered with Google
# Benchmark by one thin C++ file. Option `bench` (default on); without libbenchmark, a C++
# compiler or an x86-64 host it is left out with a message. The branch-simulation driver
# (scripts/branch_sim.sh) is plain C and builds whenever the option is on.
bench_ok = false
if get_option('bench')
  bench_common = static_library('bench_common', 'data.c', 'patterns.c', 'timer.c',
    include_directories : inc,
    dependencies : m_dep)
  branch_driver = executable('branch_driver', 'branch_driver.c',
    include_directories : inc,
    link_with : [bench_common, libtexgen_static],
    dependencies : m_dep)

  benchmark_dep = dependency('benchmark', required : false)
  bench_ok = host_machine.cpu_family() == 'x86_64'
  if not bench_ok
    message('bench: the harness needs an x86-64 host; only branch_driver is built')
  elif not benchmark_dep.found()
    message('bench: Google Benchmark (libbenchmark-dev) not found; harness disabled')
    bench_ok = false
  elif not add_languages('cpp', native : false, required : false)
    message('bench: no C++ compiler; harness disabled')
    bench_ok = false
  endif

  if bench_ok
    # Each object that needs ISA flags gets them alone (no ISA flag reaches shared code).
    bench_isa_libs = []
    bench_isa_flags = {
      'floor_sse2' : ['-msse2'],
      'floor_avx2' : ['-mavx2', '-mfma'],
      'floor_avx512' : ['-mavx512f'],
      # the uncached read-back simulation: CLFLUSHOPT, and no vectorizer moving loads across
      # the flush of their line
      'uncached' : ['-mclflushopt', '-fno-tree-vectorize'],
    }
    foreach name, flags : bench_isa_flags
      bench_isa_libs += static_library('bench_' + name, name + '.c',
        include_directories : inc,
        c_args : flags + ['-fno-lto'])
    endforeach
    # What a user would write instead, compiled the way a user would compile it.
    bench_naive = static_library('bench_naive', 'naive.c',
      include_directories : inc,
      c_args : ['-O3', '-march=native', '-fno-math-errno', '-ffp-contract=fast', '-fno-lto'])
    bench_cases = static_library('bench_cases', 'cases.c', 'modes.c', 'accuracy.c',
      '../tests/oracle.c',
      include_directories : [inc, include_directories('../tests', '../src')],
      dependencies : m_dep)
    texgen_bench = executable('texgen_bench', 'register.cc',
      include_directories : inc,
      link_with : [bench_cases, bench_naive, bench_isa_libs, bench_common, libtexgen_static],
      dependencies : [benchmark_dep, m_dep])

    # `meson test -C build --benchmark --suite quick` (or full); scripts/bench.sh is the
    # usual entry point (it also writes the report).
    bench_common_args = ['--benchmark_repetitions=3', '--benchmark_display_aggregates_only=true',
                         '--benchmark_out_format=json']
    benchmark('quick', texgen_bench,
      args : bench_common_args + ['--benchmark_min_time=0.005',
        '--benchmark_out=' + meson.current_build_dir() / 'bench-quick.json'],
      suite : 'quick', timeout : 600)
    benchmark('full', texgen_bench,
      args : bench_common_args + ['--full', '--benchmark_min_time=0.05',
        '--benchmark_out=' + meson.current_build_dir() / 'bench-full.json'],
      suite : 'full', timeout : 7200)
  endif
endif

# The benchmark tools' tests (suite 'tools'): scripts/bench_compare.py and the verdicts and
# summary of scripts/bench_report.py on hand-written JSON (bench/testdata/), and the first
# lines of texgen_bench --help. They need python3 (the standard library only); without it
# they are left out with a message.
if get_option('tests')
  bench_py = find_program('python3', required : false)
  if bench_py.found()
    bench_tools_test = files('test_bench_tools.py')
    foreach what : ['compare', 'report']
      test('bench_' + what, bench_py, args : [bench_tools_test, what, meson.project_source_root()],
        suite : 'tools', timeout : 60)
    endforeach
    if bench_ok
      test('bench_help', bench_py, args : [bench_tools_test, 'help', texgen_bench],
        suite : 'tools', timeout : 60)
    endif
  else
    message('python3 not found: the benchmark tools\' tests (suite tools) are left out')
  endif
  # every naive loop against texgen's exact tier on the bench's data (a wrong loop would make a
  # naive-vs-texgen ratio meaningless); no python needed
  if bench_ok
    test('bench_naive_check', texgen_bench, args : ['--check-naive'], suite : 'tools',
      timeout : 120)
  endif
endif
