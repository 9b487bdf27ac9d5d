# libFuzzer targets (-Dfuzz=true with clang; scripts/fuzz.sh configures build-fuzz/ with ASan and
# UBSan) and `replay`, a normal program that runs every file of fuzz/corpus/<target>/ and
# fuzz/regress/<target>/ through the same entry functions (part of `meson test`, suite fuzz).
fuzz_inc = [inc, include_directories('../src'), include_directories('../src/scene'),
            include_directories('../src/tool'), include_directories('../tests')]

# target name -> sources (the target body first; fuzz_eval reuses the tool's reader)
fuzz_targets = {
  'scene' : files('fuzz_scene.c', 'fuzz_file.c'),
  'obj' : files('fuzz_obj.c', 'fuzz_file.c'),
  'eval' : files('fuzz_eval.c', '../src/tool/evalparse.c', '../src/tool/args.c'),
  'kernels' : files('fuzz_kernels.c', '../tests/oracle.c'),
}

if fuzz_enabled
  foreach name, srcs : fuzz_targets
    executable('fuzz_' + name, srcs,
      include_directories : fuzz_inc,
      c_args : ['-fsanitize=fuzzer'],
      link_args : ['-fsanitize=fuzzer'],
      dependencies : [tgscene_dep, m_dep],
      build_by_default : true)
  endforeach
endif

if get_option('tests')
  replay_srcs = files('replay.c', 'fuzz_file.c', 'fuzz_scene.c', 'fuzz_obj.c', 'fuzz_eval.c',
    'fuzz_kernels.c', '../src/tool/evalparse.c', '../src/tool/args.c', '../tests/oracle.c')
  fuzz_replay = executable('fuzz_replay', replay_srcs,
    include_directories : fuzz_inc,
    c_args : ['-DTG_FUZZ_REPLAY=1'],
    dependencies : [tgscene_dep, m_dep])
  foreach name, srcs : fuzz_targets
    test('fuzz-replay-' + name, fuzz_replay,
      args : [name, meson.current_source_dir() / 'corpus' / name,
              meson.current_source_dir() / 'regress' / name],
      suite : 'fuzz', timeout : 60)
  endforeach
endif
