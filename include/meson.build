# The installed headers: texgen.h (what an application calls), texgen_tools.h (tools, tests and
# benchmarks), and texgen_version.h, generated here from the project's version.
version_parts = meson.project_version().split('.')
version_conf = configuration_data()
version_conf.set('TG_VERSION_MAJOR', version_parts[0])
version_conf.set('TG_VERSION_MINOR', version_parts[1])
version_conf.set('TG_VERSION_PATCH', version_parts[2])
version_conf.set('TG_VERSION_STRING', meson.project_version())
configure_file(input : 'texgen_version.h.in', output : 'texgen_version.h',
  configuration : version_conf, install : true,
  install_dir : get_option('includedir'))
install_headers('texgen.h', 'texgen_tools.h')
