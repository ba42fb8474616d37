# dener_core: the world, the network, the reward, the learner. No I/O beyond checkpoints, no
# OpenCV, no DDS. A static library linked into libdener (the C ABI) and into the unit tests.
add_library(dener_core STATIC
  src/config.cpp
  src/grid.cpp
  src/network.cpp
  src/world.cpp
  src/thread_pool.cpp
  src/vecenv.cpp
)
target_include_directories(dener_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(dener_core PUBLIC Eigen3::Eigen Threads::Threads)
dener_warnings(dener_core)
