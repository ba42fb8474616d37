# dener_core: the world, the network, the reward, the learner, evaluation and run directories.
# No I/O beyond checkpoints and run directories, no
# OpenCV, no DDS. A static library linked into libdener (the C ABI) and into the unit tests.
add_library(dener_core STATIC
  src/config.cpp
  src/grid.cpp
  src/network.cpp
  src/world.cpp
  src/deploy.cpp
  src/thread_pool.cpp
  src/vecenv.cpp
  src/atomic_file.cpp
  src/regular_file.cpp
  src/kill_point.cpp
  src/learn/safetensors.cpp
  src/learn/tensor_io.cpp
  src/learn/checkpoint.cpp
  src/learn/storage_log.cpp
  src/learn/config_json.cpp
  src/learn/make_learner.cpp
  src/learn/mlp.cpp
  src/learn/trainer.cpp
  src/learn/trainer_config.cpp
  src/learn/maddpg/maddpg.cpp
  src/learn/maddpg/maddpg_learner.cpp
  src/learn/maddpg/replay.cpp
  src/learn/mappo/ppo.cpp
  src/learn/mappo/mappo_learner.cpp
  src/learn/mappo/mappo_checkpoint.cpp
  src/eval/evaluate.cpp
  src/eval/report_json.cpp
  src/run/run_config.cpp
  src/run/metrics_csv.cpp
  src/run/run_files.cpp
  src/run/run.cpp
  src/run/run_train.cpp
)
target_include_directories(dener_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(dener_core PUBLIC Eigen3::Eigen Threads::Threads)
# The config tables' machinery (dener/boundary/field.hpp, standard library only; its target
# gives no access to dener.h). PUBLIC: core's headers include it.
target_link_libraries(dener_core PUBLIC $<BUILD_INTERFACE:dener_field>)
# JSON headers of the safetensors checkpoints (header-only; not part of core's interface).
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(dener_core PRIVATE nlohmann_json::nlohmann_json)
# CRC-32 of the replay log's segments (storage_log.cpp).
find_package(ZLIB REQUIRED)
target_link_libraries(dener_core PRIVATE ZLIB::ZLIB)
dener_warnings(dener_core)
