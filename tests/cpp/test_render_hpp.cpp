// render.hpp: Options (defaults, owned title), snapshots, the Recorder, and errors carrying
// libdener_render's own message. Pixel-level checks of the drawing itself are in tests/render.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "dener/render.hpp"
#include "expect.hpp"
#include "temp_dir.hpp"

namespace {

using dener_test::Contains;
using dener_test::expect_error;

dener::render::Options small() {
  return dener::render::Options{}
      .set(&dener_render_options::width, 120)
      .set(&dener_render_options::height, 90)
      .set(&dener_render_options::margin, 8);
}

TEST(CppRender, AbiAndDefaults) {
  EXPECT_EQ(dener::render::abi_version(), DENER_RENDER_ABI_VERSION);
  EXPECT_NO_THROW(dener::render::check_abi());
  EXPECT_EQ(expect_error([] { dener::render::check_abi(DENER_RENDER_ABI_VERSION + 1); }).status(), DENER_ERR_STATE);

  dener_render_options c{};
  ASSERT_EQ(dener_render_options_default(&c, sizeof c), DENER_OK);
  const dener::render::Options o;
  EXPECT_EQ(std::memcmp(&o.c(), &c, sizeof c), 0);
  EXPECT_TRUE(o.title().empty());
  EXPECT_EQ(o->title, nullptr);
}

TEST(CppRender, TheTitleIsOwnedByEachCopy) {
  auto original = std::make_unique<dener::render::Options>(small());
  original->title("a title that does not fit in a short-string buffer");
  dener::render::Options copy = *original;
  EXPECT_NE(copy->title, (*original)->title);
  EXPECT_STREQ(copy->title, "a title that does not fit in a short-string buffer");
  dener::render::Options moved = std::move(*original);
  original.reset();  // the copy and the moved-to object must not point into it
  EXPECT_STREQ(copy->title, moved->title);
  copy = moved;
  EXPECT_NE(copy->title, moved->title);
  copy.title("");
  EXPECT_EQ(copy->title, nullptr);

  dener::World w{dener::WorldConfig{}};
  EXPECT_NO_THROW(moved.validate());
  EXPECT_EQ(dener::render::snapshot_rgb(w, moved).size(), 120u * 90u * 3u);
}

TEST(CppRender, SnapshotsMatchTheCApi) {
  dener::World w{dener::WorldConfig{}};
  const dener::render::Options o = small();
  const std::vector<uint8_t> rgb = dener::render::snapshot_rgb(w, o);
  std::vector<uint8_t> c(rgb.size());
  ASSERT_EQ(dener_render_snapshot_rgb(w.get(), &o.c(), c.data(), c.size()), DENER_OK);
  EXPECT_EQ(rgb, c);

  const dener_render_layout l = dener::render::layout(w, o);
  EXPECT_EQ(l.width, 120);
  EXPECT_EQ(l.height, 90);

  dener::test::TempDir dir;
  dener::render::snapshot_png(w, dir.path() / "s.png", o);
  std::ifstream in(dir.path() / "s.png", std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  EXPECT_EQ(std::memcmp(sig, "\x89PNG\r\n\x1a\n", 8), 0);
}

TEST(CppRender, ErrorsCarryTheRenderersMessage) {
  dener::World w{dener::WorldConfig{}};
  dener::render::Options o = small();
  o.set(&dener_render_options::width, 5);
  dener::Error e = expect_error([&] { (void)dener::render::snapshot_rgb(w, o); });
  EXPECT_EQ(e.status(), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_TRUE(Contains(e.what(), "width"));  // from dener_render_last_error(), not libdener's
  EXPECT_EQ(expect_error([&] { o.validate(); }).status(), DENER_ERR_INVALID_ARGUMENT);

  std::vector<uint8_t> short_rgb(120 * 90 * 3 - 1);
  e = expect_error([&] { dener::render::snapshot_rgb(w, short_rgb, small()); });
  EXPECT_EQ(e.status(), DENER_ERR_BUFFER_TOO_SMALL);

  dener::test::TempDir dir;
  e = expect_error([&] { dener::render::snapshot_png(w, dir.path() / "no" / "such" / "dir.png", small()); });
  EXPECT_EQ(e.status(), DENER_ERR_IO);

  // A world borrowed from nothing (a null view) is reported, not dereferenced.
  e = expect_error([&] { (void)dener::render::snapshot_rgb(dener::WorldView{}, small()); });
  EXPECT_EQ(e.status(), DENER_ERR_NULL_POINTER);
}

TEST(CppRender, RecorderCapturesFramesAndDrawsThem) {
  dener::World w{dener::WorldConfig{}};
  dener::render::Recorder rec(w, small());
  EXPECT_EQ(rec.frame_count(), 0);
  EXPECT_EQ(expect_error([&] { (void)rec.trajectory_rgb(); }).status(), DENER_ERR_STATE);

  const std::vector<double> u(static_cast<size_t>(w.info().n_agents) * 2, 0.5);
  for (int t = 0; t < 3; ++t) {
    rec.capture(w);
    w.step(u);
  }
  EXPECT_EQ(rec.frame_count(), 3);
  EXPECT_EQ(rec.frame_rgb(0).size(), 120u * 90u * 3u);
  EXPECT_NE(rec.frame_rgb(0), rec.frame_rgb(2));  // the agents moved
  EXPECT_EQ(rec.trajectory_rgb().size(), 120u * 90u * 3u);
  EXPECT_EQ(expect_error([&] { (void)rec.frame_rgb(3); }).status(), DENER_ERR_INVALID_ARGUMENT);

  dener::test::TempDir dir;
  EXPECT_EQ(rec.video(dir.path() / "v.avi", 10.0), DENER_VIDEO_AVI_MJPG);
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "v.avi"));
  rec.trajectory_png(dir.path() / "t.png");
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "t.png"));

  // A world of another shape is refused.
  dener::World other{dener::WorldConfig{}.set(&dener_world_config::n_pursuers, 5)};
  EXPECT_EQ(expect_error([&] { rec.capture(other); }).status(), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(rec.frame_count(), 3);

  dener::render::Recorder moved(std::move(rec));
  EXPECT_EQ(moved.frame_count(), 3);
  moved.clear();
  EXPECT_EQ(moved.frame_count(), 0);
}

}  // namespace
