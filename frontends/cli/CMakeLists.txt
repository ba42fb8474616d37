# The `dener` program. A front end: it uses only the C ABIs, never core/: libdener's and
# libdener_render's through the C++ binding (dener_cpp: dener.hpp, render.hpp), libdener_dds's
# (dds.h) directly.
find_package(CLI11 CONFIG REQUIRED)
find_package(tomlplusplus REQUIRED)   # Debian: libtomlplusplus-dev, a shared library
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenSSL 3 REQUIRED)      # Debian: libssl-dev; dener keystore

add_executable(dener_cli
  main.cpp
  config_file.cpp
  toml_guard.cpp
  toml_file.cpp
  text_file.cpp
  sim.cpp
  train.cpp
  progress_view.cpp
  evaluate.cpp
  policy_file.cpp
  render.cpp
  render_episode.cpp
  bench.cpp
  sweep.cpp
  sweep_spec.cpp
  sweep_state.cpp
  report.cpp
  keystore.cpp
)
target_link_libraries(dener_cli PRIVATE dener::cpp dener::render CLI11::CLI11 tomlplusplus::tomlplusplus
  nlohmann_json::nlohmann_json OpenSSL::Crypto)
set_target_properties(dener_cli PROPERTIES
  OUTPUT_NAME dener
  # The installed program finds libdener next to it in any prefix.
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
# deploy and simproxy: only with libdener_dds (DENER_BUILD_DDS).
if(DENER_BUILD_DDS)
  target_sources(dener_cli PRIVATE dds_commands.cpp deploy.cpp simproxy.cpp)
  target_link_libraries(dener_cli PRIVATE dener_dds)
  target_compile_definitions(dener_cli PRIVATE DENER_CLI_WITH_DDS)
endif()
dener_warnings(dener_cli)
# dener report draws its figures with this tree's examples/plots/plot_sweep.py (an installed
# dener uses <prefix>/share/dener/plot_sweep.py).
target_compile_definitions(dener_cli PRIVATE DENER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(FILES ${PROJECT_SOURCE_DIR}/examples/plots/plot_sweep.py ${PROJECT_SOURCE_DIR}/examples/plots/plot_runs.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/dener)
# GCC 12's -Wrestrict misfires inside libstdc++'s std::string concatenation at -O3 (GCC bugs
# 105329, 105651): a false positive, not a bug here.
target_compile_options(dener_cli PRIVATE $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,14>>:-Wno-restrict>)

install(TARGETS dener_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
